"""Pictures and the interactive viewer.

* ``topview`` — matplotlib top views of a height map (PNG, no display).
* ``strider-plan view`` — click footholds in meshcat: ``server`` (meshcat's tornado bridge with the
  page and the JSON API on one origin), ``app`` (the API's actions), ``session`` (the clicked
  sequence, judged by the planner's step checker), ``requests`` (schema checks), ``scene``
  (meshcat drawing), ``robot`` (Pinocchio's meshcat visualiser), ``posture`` (placo IK ghost),
  ``execute`` (MuJoCo run with the motion recorded), ``static/`` (page HTML, JS, CSS), ``cli``.
"""
