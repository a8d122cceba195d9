"""The command generator: tasks → 15-D commands, phases, hand targets (and kinematic playback).

Modules: ``state`` (MeasuredState in, CommandTick out), ``generator`` (CommandGenerator),
``clips`` (hand-pose clip format, FK converter, procedural clips), ``playback`` (the IK posing the
robot through the command stream). The simulator runner adapts the generator in
``strider_plan.sim.sources.GeneratorSource``.
"""
