"""Drawing helpers below every user: pictures and meshcat drawers that know no planner, runner or viewer.

* ``topview`` — matplotlib top views of a height map (PNG, no display);
* ``scene`` — meshcat drawing of terrain, objects, footholds, swing curves (``SceneDrawer``);
* ``robot`` — Pinocchio's meshcat visualiser of the robot (``RobotView``).
"""
