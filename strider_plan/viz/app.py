"""The viewer's actions (`/api/<action>`): session state, verdicts and what they draw in meshcat.

`ViewApp` is used from one worker thread only (it owns the meshcat client, whose ZMQ socket must
not be shared); `strider_plan.viz.server` runs every request through that thread.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ..draw.robot import RobotView
from ..draw.scene import SceneDrawer, SceneStyle, quiet_visualizer
from ..planning.plan import FootPose, FootstepPlan
from .capabilities import Unavailable, probe
from .posture import StancePosture
from .requests import RequestError, empty_request, foothold_request, goal_request
from .session import FootstepSession, Verdict, swing_curve


class ViewApp:
    """Clicking session + meshcat drawing; `handle(action, body)` answers one API request."""

    def __init__(self, session: FootstepSession, zmq_url: str, *, robot: bool = True, style: SceneStyle = SceneStyle(), policies: tuple[str, str] = ("replay", "hold")) -> None:
        self.session = session
        self.style = style
        self.vis = quiet_visualizer(zmq_url)
        self.draw = SceneDrawer(self.vis, session.cfg, style)
        self.with_robot = robot
        self.robot: RobotView | None = None
        self.ghost: RobotView | None = None
        self.last: Verdict | None = None
        self.plan_result: tuple[int, FootstepPlan] | None = None  # (sequence length it starts after, plan)
        self.posture = StancePosture(session.cfg)
        #: Lower and upper policies "Execute" runs (names or paths, as `strider-plan run` takes them).
        self.run_policies = policies
        self._actions: dict[str, Callable[[dict], dict]] = {
            "state": self.state,
            "foothold": self.foothold,
            "undo": self.undo,
            "clear": self.clear,
            "plan": self.plan,
            "adopt": self.adopt,
            "execute": self.execute,
            "save": self.save,
        }

    # ---------------------------------------------------------------- setup

    def setup(self) -> None:
        """Draw the static scene: terrain, objects, start stance and the robot standing at the start."""
        s = self.session
        self.vis["strider"].delete()
        self.draw.draw_terrain(s.hm)
        self.draw.draw_objects(s.scen.objects)
        self.draw.draw_stance(s.start.left, s.start.right)
        if self.with_robot:
            self.robot = RobotView(s.cfg, self.vis, "strider/robot", mesh_cell=self.style.robot_mesh_cell)
            x, y, yaw = s.scen.start
            self.robot.stand(x, y, yaw, z=0.5 * (s.start.left.z + s.start.right.z))
            self.ghost = RobotView(s.cfg, self.vis, "strider/ghost", rgba=self.style.ghost_rgba, model=self.robot.model, geom=self.robot.viz.visual_model, mesh_cell=self.style.ghost_mesh_cell)
            self.ghost.hide()

    def close(self) -> None:
        """Close the meshcat client's socket (the server thread owns the other end)."""
        self.vis.window.zmq_socket.close(linger=0)

    @property
    def actions(self) -> tuple[str, ...]:
        return tuple(self._actions)

    def handle(self, action: str, body: dict) -> dict:
        if action not in self._actions:
            raise RequestError(f"unknown action {action!r}; expected one of {list(self._actions)}")
        return self._actions[action](body)

    # ---------------------------------------------------------------- actions

    def state(self, body: dict) -> dict:
        empty_request(body, "state")
        out = self.session.state_json()
        out["capabilities"] = self.capabilities()
        out["style"] = {k: v for k, v in asdict(self.style).items() if isinstance(v, int) and k.endswith(("ed", "plan", "goal", "swing", "color"))}
        out["last"] = None if self.last is None else self.last.to_json()
        return out

    def capabilities(self) -> dict:
        """Which of planner, IK and runner this install has (the page greys out what is missing)."""
        probes = {
            "plan": probe("strider_plan.planning.planner", ("FootstepPlanner",), "the footstep planner"),
            "ik": probe("strider_plan.wbik", ("WholeBodyIK",), "the whole-body IK"),
            "execute": probe("strider_plan.sim.runner", ("run", "RunOptions"), "the MuJoCo runner"),
        }
        return {k: {"available": c.available, "message": c.message} for k, c in probes.items()}

    def foothold(self, body: dict) -> dict:
        req = foothold_request(body, self.session.hm.extent)
        v = self.session.evaluate(req.x, req.y, req.yaw, req.side)
        self.last = v
        pose = None if v.z is None else FootPose(v.x, v.y, v.z, v.yaw)
        swing = None if v.swing is None else v.swing.points
        index = None
        if v.accepted:
            self.session.add(v)
            index = len(self.session.steps) - 1
            self.draw.draw_step(index, pose, swing)
        self.draw.draw_candidate(pose, v.accepted, swing)
        out = v.to_json()
        out["index"] = index
        out["sequence_length"] = len(self.session.steps)
        out["next_side"] = self.session.next_side()
        out["ik"] = None if pose is None else self.preview_posture(v)
        return out

    def preview_posture(self, v: Verdict) -> dict:
        """Whole-body IK at the stance the step would make (both feet down); shown as the ghost."""
        stance = self.session.stance if v.accepted else self.session.stance_with(v.side, FootPose(v.x, v.y, v.z, v.yaw))
        res = self.posture.solve(stance)
        if self.ghost is not None:
            self.ghost.show(self.ghost_q(res.q))
        return {"feasible": res.feasible, "reasons": res.reasons, "height": res.posture.height, "com_margin": res.com_margin, "solve_time_s": res.solve_time_s}

    def ghost_q(self, q_ik: np.ndarray) -> np.ndarray:
        """The IK's configuration on the viewer's Pinocchio model (joints matched by name)."""
        from ..frames import quat_to_mat
        from ..robots import pin_q

        joints = self.posture.ik.joints_of(q_ik)
        return pin_q(self.session.cfg, self.ghost.model, joints, q_ik[:3], quat_to_mat(q_ik[3:7], "xyzw"))

    def undo(self, body: dict) -> dict:
        empty_request(body, "undo")
        st = self.session.undo()
        if st is not None:
            self.draw.delete_step(len(self.session.steps))
        self.draw.draw_candidate(None, True, None)
        self._hide_ghost()
        return {"removed": None if st is None else asdict(st), "sequence_length": len(self.session.steps), "next_side": self.session.next_side()}

    def clear(self, body: dict) -> dict:
        empty_request(body, "clear")
        n = self.session.clear()
        self.draw.clear_sequence()
        self.draw.draw_candidate(None, True, None)
        self.draw.clear_plan()
        self.draw.clear_executed()
        self._hide_ghost()
        return {"removed": n, "sequence_length": 0, "next_side": self.session.next_side()}

    def _hide_ghost(self) -> None:
        if self.ghost is not None:
            self.ghost.hide()

    def plan(self, body: dict) -> dict:
        """Plan from the current stance (after the clicked steps) to a pelvis goal and draw it."""
        req = goal_request(body, self.session.hm.extent)
        s = self.session
        stance = s.stance
        plan = s.planner.plan(stance, (req.x, req.y, req.yaw), first_side=s.next_side() if s.steps else None, time_limit=s.params.plan_time_limit)
        feet = {"left": stance.left, "right": stance.right}
        drawn = []
        for st in plan.steps:
            drawn.append((st.pose, swing_curve(feet[st.side], st.pose, st.swing_height, s.params.swing_samples)))
            feet[st.side] = st.pose
        goal_z = float(np.nan_to_num(s.hm.lookup_exact(np.array(req.x), np.array(req.y)), nan=0.0))
        self.draw.draw_plan(FootPose(req.x, req.y, goal_z, req.yaw), drawn)
        self.plan_result = (len(s.steps), plan)
        out = plan.to_json()
        out["goal"] = [req.x, req.y, req.yaw]
        return out

    def adopt(self, body: dict) -> dict:
        """Append the last plan's steps to the clicked sequence (when it still starts where it ends)."""
        empty_request(body, "adopt")
        s = self.session
        if self.plan_result is None or self.plan_result[1].status != "solved":
            raise RequestError("no solved plan to adopt: plan to a goal first")
        base, plan = self.plan_result
        if base != len(s.steps):
            raise RequestError("the sequence changed since the plan was made: plan again")
        for st in plan.steps:
            start = s.stance.foot(st.side)
            s.steps.append(st)
            self.draw.draw_step(len(s.steps) - 1, st.pose, swing_curve(start, st.pose, st.swing_height, s.params.swing_samples))
        self.plan_result = None
        self.draw.clear_plan()
        return {"added": len(plan.steps), "sequence_length": len(s.steps), "next_side": s.next_side()}

    def execute(self, body: dict) -> dict:
        """Run the clicked sequence in MuJoCo (`strider_plan.sim.runner.run`) and show what happened:
        measured touchdown footholds (purple) beside the commanded ones (green), the executed
        pelvis path, and the robot in its final simulated pose."""
        empty_request(body, "execute")
        s = self.session
        if not s.steps:
            raise RequestError("the sequence is empty: click at least one accepted foothold before executing")
        cap = self.capabilities()["execute"]
        if not cap["available"]:
            raise Unavailable(cap["message"])
        from ..robots import pin_q
        from .execute import execute

        res, traj = execute(s.to_scenario(), s.cfg, *self.run_policies)
        rep = res.report
        measured = [FootPose(**st["measured"]) for st in rep.get("steps", []) if st.get("touched") and st.get("measured")]
        self.draw.draw_executed(measured, np.asarray(res.pelvis))
        self._hide_ghost()
        if self.robot is not None and len(traj):
            qs = [pin_q(s.cfg, self.robot.model, q, p, R) for q, p, R in zip(traj.q, traj.base_pos, traj.base_R)]
            self.robot.show(qs[-1])
            self.vis.set_animation(self.robot.animation(qs, traj.t), play=True, repetitions=1)
        summ = rep.get("summary", {})
        e2d = summ.get("e2d_mm_mean")
        text = (
            f"executed {summ.get('steps_touched', len(measured))}/{summ.get('steps_commanded', len(s.steps))} steps "
            f"({self.run_policies[0]}/{self.run_policies[1]}), {rep.get('sim_time_s', 0.0):.1f} s simulated"
            + (f", mean e2D {e2d:.1f} mm" if e2d is not None else "")
            + (f"; FELL at {rep['fall_time_s']:.2f} s ({rep.get('fall_reason')})" if rep.get("fell") else "")
        )
        return {"summary": text, "fell": bool(rep.get("fell")), "metrics": summ, "frames": len(traj), "executed": [asdict(f) for f in measured], "commanded": [asdict(st.pose) for st in s.steps]}

    def save(self, body: dict) -> dict:
        empty_request(body, "save")
        if self.session.save_path is None:
            raise RequestError("no save path: start the viewer with --save OUT.yaml")
        if not self.session.steps:
            raise RequestError("the sequence is empty: click at least one accepted foothold before saving")
        path: Path = self.session.save()
        return {"path": str(path), "steps": len(self.session.steps)}
