"""The command generator: tasks → 15-D commands, phases, hand targets (and kinematic playback).

Modules: ``layout`` (the 15-D command layout), ``state`` (MeasuredState and BodyFrames in,
CommandTick out), ``params`` (GeneratorParams, GeneratorError, TaskReport), ``footsteps`` (the
planner entry, clamps, checked plans), ``expansion`` (a task → actions), ``actions``,
``generator`` (CommandGenerator: its state and the tick), ``cli`` (``strider-plan playback``),
``clips`` (hand-pose clip format, FK converter, procedural clips), ``playback`` (the IK posing the
robot through the command stream). The simulator runner adapts the generator in
``strider_plan.sim.sources.GeneratorSource``.
"""
