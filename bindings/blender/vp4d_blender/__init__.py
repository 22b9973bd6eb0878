"""vp4d for Blender: plan camera drones that film the scene's actors.

The operator "Plan drone cameras" (`bpy.ops.vp4d.plan_drone_cameras`) reads
the open scene (see `scene`: the set, the actors in "Actors", the cameras in
"Drones"), plans through the vp4d Python package bundled with the
extension, smooths the plan into the trajectories the drones can fly, and
writes one keyframed camera per drone into the collection "vp4d plan" (see
`keys`). The panel is in the 3D view's sidebar, tab "vp4d".

Interactively the planner runs in a background thread behind a modal
operator, with Blender's progress indicator, and Esc cancels; in background
mode (`blender --background`, or the `bpy` module) the operator plans
synchronously with the same progress callback. bpy data is only touched on
the main thread.
"""

from __future__ import annotations

import re
import threading
from typing import Optional

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty

from . import keys, scene

KEYINGS = [
    ("FLYABLE", "Flyable trajectory", "Key the trajectory the drones can fly within their limits (smoothed, re-timed, checked for clearance), as Bezier keys at every frame"),
    ("STEPS", "Step poses", "Key the plan's poses at the step frames with linear moves between them"),
]

PLANNERS = [
    ("view_search", "View search", "Sequential with the best-first view search: within 1 % of value iteration, much faster (the default)"),
    ("sequential", "Sequential (value iteration)", "Greedy, one drone after the other, each by value iteration"),
    ("sequential_unconstrained", "Sequential (unconstrained)", "Greedy, drones may come close to each other"),
    ("coordinated", "Coordinated", "CBS-style coordination of the drones' plans (never below sequential)"),
    ("coordinated_search", "Coordinated (view search)", "Coordinated, with the best-first view search per drone"),
    ("myopic", "Myopic", "Baseline: each drone takes the best next step only"),
    ("formation", "Formation", "Baseline: drones keep formations around the actors"),
    ("formation_flyable", "Formation (flyable)", "Baseline: the formations tracked within the drones' limits"),
]


def _settings_props(cls):
    """Adds the planning settings as properties to `cls` (the operator and
    the scene's settings share them, so the panel can hand them over)."""
    if "__annotations__" not in cls.__dict__:  # not a base class's
        cls.__annotations__ = {}
    ann = cls.__annotations__
    ann["planner"] = EnumProperty(name="Planner", items=PLANNERS, default="view_search", description="vp4d planner")
    ann["frame_step"] = IntProperty(
        name="Frame step", default=12, min=1, soft_max=240, description="Frames per plan step (from the first frame to the last)"
    )
    ann["altitude"] = FloatProperty(
        name="Altitude", default=0.0, min=0.0, unit="LENGTH", description="Flying altitude of every drone (0: each camera's own start height)"
    )
    ann["max_speed"] = FloatProperty(name="Max speed", default=2.0, min=0.0, description="Drone speed limit (m/s)")
    ann["max_yaw_rate"] = FloatProperty(name="Max yaw rate", default=0.8, min=0.0, description="Drone turn rate limit (rad/s)")
    ann["max_acceleration"] = FloatProperty(
        name="Max acceleration", default=3.0, min=0.001, description="Drone acceleration limit (m/s^2)"
    )
    ann["safety_radius"] = FloatProperty(
        name="Safety radius", default=0.5, min=0.0, unit="LENGTH", description="Drones keep this far from the set and from each other"
    )
    ann["cell_size"] = FloatProperty(
        name="Cell size", default=1.0, min=0.05, unit="LENGTH", description="Planning lattice cell (the drones move between cell centres)"
    )
    ann["margin"] = FloatProperty(
        name="Margin", default=5.0, min=0.0, unit="LENGTH", description="Free space around the scene's ground bounds"
    )
    ann["render_scale"] = FloatProperty(
        name="Render scale",
        default=0.1,
        min=0.01,
        max=1.0,
        description="Fraction of each camera's resolution vp4d renders its candidate views at (0.1: 400 x 300 of 4000 x 3000)",
    )
    ann["keying"] = EnumProperty(name="Keys", items=KEYINGS, default="FLYABLE", description="What the cameras' keys follow")
    ann["draw_paths"] = BoolProperty(name="Draw paths", default=True, description="Add each drone's path as a curve")
    return cls


SETTING_NAMES = (
    "planner",
    "frame_step",
    "altitude",
    "max_speed",
    "max_yaw_rate",
    "max_acceleration",
    "safety_radius",
    "cell_size",
    "margin",
    "render_scale",
    "keying",
    "draw_paths",
)


@_settings_props
class VP4D_PG_settings(bpy.types.PropertyGroup):
    """The panel's planning settings (`scene.vp4d`)."""


class PlanJob:
    """One planning run in a background thread. vp4d calls the progress
    callback on the thread that plans (that background thread): it only
    stores the fraction and reads the cancel flag, and touches no bpy data.
    vp4d reports progress after each drone, so Esc takes effect at the next
    drone (the last drone's plan always finishes).

    With `sample_rate` (Hz) the plan is then smoothed into the flyable
    trajectory sampled at that rate (milliseconds; no progress), with the
    drones' own limits; a flight that fails its clearance check is kept
    and reported, since it is what the drones would fly. `drone_names`
    name the drones in that report."""

    def __init__(self, world, planner: str, render_scale: float, sample_rate: Optional[float] = None, drone_names=()):
        self.world = world
        self.planner = planner
        self.render_scale = render_scale
        self.sample_rate = sample_rate
        self.drone_names = list(drone_names)
        self.fraction = 0.0
        self.cancel = threading.Event()
        self.done = threading.Event()
        self.result: Optional[keys.PlanResult] = None
        self.error: Optional[BaseException] = None
        self.thread: Optional[threading.Thread] = None

    def progress(self, fraction: float) -> bool:
        self.fraction = float(fraction)
        return not self.cancel.is_set()

    def run(self) -> None:
        import vp4d

        try:
            with vp4d.plan(
                self.world, planner=self.planner, render_scale=self.render_scale, progress=self.progress
            ) as plan:
                result = keys.PlanResult.from_plan(plan, self.planner)
                if self.sample_rate is not None:
                    with plan.smooth(self.world, sample_rate=self.sample_rate, allow_violations=True) as smoothed:
                        result.flight = keys.Flight.from_smoothed(smoothed, self.drone_names)
                self.result = result
        except BaseException as e:  # reported on the main thread
            self.error = e
        finally:
            self.world.close()
            self.done.set()

    def start(self) -> None:
        self.thread = threading.Thread(target=self.run, name="vp4d plan", daemon=True)
        self.thread.start()


def _error_text(e: BaseException, data: Optional[scene.SceneInput] = None) -> str:
    """One line for the report: vp4d's own message for its errors, with the
    Blender object named where vp4d names a drone or actor by its index
    (`drones[1]` -> `drones[1] (camera "Cam.B")`)."""
    message = getattr(e, "message", None) or str(e) or type(e).__name__
    if data is not None:
        named = {"drones": ("camera", [d.name for d in data.drones]), "actors": ("actor", [a.name for a in data.actors])}

        def name(m: re.Match) -> str:
            kind, names = named[m.group(1)]
            i = int(m.group(2))
            return f'{m.group(0)} ({kind} "{names[i]}")' if i < len(names) else m.group(0)

        message = re.sub(r"\b(drones|actors)\[(\d+)\]", name, message)
    return f"vp4d: {message}"


class VP4D_OT_plan_drone_cameras(bpy.types.Operator):
    """Plan the drone cameras' flight to film the actors (Esc cancels)"""

    bl_idname = "vp4d.plan_drone_cameras"
    bl_label = "Plan drone cameras"
    bl_options = {"REGISTER", "UNDO"}

    _job: Optional[PlanJob] = None
    _timer = None
    _data: Optional[scene.SceneInput] = None

    def _settings(self) -> scene.Settings:
        # Blender keeps float properties in single precision: 0.8 reads back
        # as 0.800000011920929; hand vp4d the decimal the user typed.
        def typed(v: float) -> float:
            return float(f"{v:.7g}")

        return scene.Settings(
            planner=self.planner,
            frame_step=self.frame_step,
            altitude=typed(self.altitude),
            max_speed=typed(self.max_speed),
            max_yaw_rate=typed(self.max_yaw_rate),
            max_acceleration=typed(self.max_acceleration),
            safety_radius=typed(self.safety_radius),
            cell_size=typed(self.cell_size),
            margin=typed(self.margin),
            render_scale=typed(self.render_scale),
        )

    def _prepare(self, context) -> Optional[PlanJob]:
        """Reads the scene and builds the world on the main thread; None
        (after reporting) when that fails."""
        try:
            import vp4d  # noqa: F401  (the bundled wheel; a clear error if it is missing)
        except ImportError as e:
            self.report({"ERROR"}, f"vp4d: the vp4d Python package is not installed ({e})")
            return None
        settings = self._settings()
        try:
            self._data = scene.read_scene(context, settings)
            world = scene.build_world(self._data, settings)
        except (scene.SceneError, vp4d.Error) as e:
            self.report({"ERROR"}, _error_text(e, self._data))
            return None
        for w in self._data.warnings:
            self.report({"WARNING"}, f"vp4d: {w}")
        rate = keys.flight_sample_rate(self._data.frame_rate) if self.keying == "FLYABLE" else None
        return PlanJob(world, settings.planner, settings.render_scale, rate, [d.name for d in self._data.drones])

    def _finish(self, context, job: PlanJob) -> set:
        import vp4d

        if isinstance(job.error, vp4d.CancelledError):
            self.report({"WARNING"}, "vp4d: planning cancelled")
            return {"CANCELLED"}
        if job.error is not None:
            self.report({"ERROR"}, _error_text(job.error, self._data))
            return {"CANCELLED"}
        r = job.result
        line = (
            f"vp4d: planned {len(r.trajectories)} drones over {self._data.horizon} steps, "
            f"mean view reward {r.mean_view_reward:.1f}"
        )
        if r.flight is not None:
            line += f"; {r.flight.summary()}"
        keys.write_plan(context, self._data, r, draw_paths=self.draw_paths, report=line)
        self.report({"INFO"}, line)
        if r.flight is not None and not r.flight.clear:
            self.report({"WARNING"}, f"vp4d: the keyed flight fails its clearance check, first: {r.flight.first_violation}")
        return {"FINISHED"}

    def execute(self, context):
        """Plans synchronously (scripts and background mode)."""
        job = self._prepare(context)
        if job is None:
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0.0, 1.0)

        def progress(fraction: float) -> bool:
            # Synchronous: the callback runs on the calling thread only when
            # vp4d calls it from there; it updates nothing of bpy but the bar.
            job.fraction = float(fraction)
            if threading.current_thread() is threading.main_thread():
                wm.progress_update(job.fraction)
            return True

        job.progress = progress
        try:
            job.run()
        finally:
            wm.progress_end()
        return self._finish(context, job)

    def invoke(self, context, event):
        """Plans in a background thread, behind a modal handler that shows
        progress and lets Esc cancel."""
        if bpy.app.background or context.window is None:
            return self.execute(context)
        job = self._prepare(context)
        if job is None:
            return {"CANCELLED"}
        self._job = job
        wm = context.window_manager
        wm.progress_begin(0.0, 1.0)
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        job.start()
        context.workspace.status_text_set("vp4d: planning drone cameras (Esc cancels)")
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        job = self._job
        if event.type == "ESC" and event.value == "PRESS":
            job.cancel.set()  # the next progress callback returns False
            context.workspace.status_text_set("vp4d: cancelling...")
            return {"RUNNING_MODAL"}  # Esc is ours while planning
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        wm = context.window_manager
        wm.progress_update(job.fraction)
        if not job.done.is_set():
            return {"PASS_THROUGH"}
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)
        return self._finish(context, job)

    def cancel(self, context):
        """Blender ends the modal operator (file load, quit): stop planning."""
        if self._job is not None:
            self._job.cancel.set()
            self._job.done.wait(10.0)
        if self._timer is not None:
            context.window_manager.event_timer_remove(self._timer)
        context.window_manager.progress_end()


_settings_props(VP4D_OT_plan_drone_cameras)


class VIEW3D_PT_vp4d(bpy.types.Panel):
    """The sidebar panel: settings, the button, the last run's result."""

    bl_label = "vp4d drone cameras"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "vp4d"

    def draw(self, context):
        layout = self.layout
        s = context.scene.vp4d
        layout.use_property_split = True
        for name in SETTING_NAMES:
            layout.prop(s, name)
        op = layout.operator(VP4D_OT_plan_drone_cameras.bl_idname, icon="OUTLINER_OB_CAMERA")
        for name in SETTING_NAMES:
            setattr(op, name, getattr(s, name))
        report = context.scene.get("vp4d_report")
        if report:
            layout.label(text=str(report).removeprefix("vp4d: "))


CLASSES = (VP4D_PG_settings, VP4D_OT_plan_drone_cameras, VIEW3D_PT_vp4d)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.vp4d = PointerProperty(type=VP4D_PG_settings)


def unregister() -> None:
    del bpy.types.Scene.vp4d
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
