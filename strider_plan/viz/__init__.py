"""The interactive viewer, ``strider-plan view``: click footholds in meshcat.

``server`` (meshcat's tornado bridge with the page and the JSON API on one origin), ``app`` (the
API's actions), ``session`` (the clicked sequence, judged by the planner's step checker),
``requests`` (the API's request models), ``posture`` (placo IK ghost), ``execute`` (MuJoCo run
with the motion recorded), ``static/`` (page HTML, JS, CSS), ``cli``. The drawing itself is in
``strider_plan.draw``.
"""
