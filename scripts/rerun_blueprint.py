"""Writes itersteer's default Rerun blueprint (an .rbl file).

Usage: python scripts/rerun_blueprint.py OUT.rbl [APPLICATION_ID] [--at-end]
           [--eye X,Y,Z,TX,TY,TZ]

APPLICATION_ID defaults to `itersteer`, the id `rerun mcap convert
--application-id itersteer` gives a recording. With --at-end the viewer opens
on the end of the run instead of its start. --eye places the top view's
camera at (X, Y, Z) looking at (TX, TY, TZ), in metres in the world frame;
without it the view frames the whole scene.

Needs the rerun-sdk Python package (the same one that installs the `rerun`
viewer). The blueprint lays out a recording of `itersteer run`: the top view
of the world, the robot, its track and the active plan; v, a and j (measured,
true, reference) against their limits; the tracking errors; the event log.
"""

import sys

import rerun as rr
import rerun.blueprint as rrb

# The series of each /signals channel, in the order of its values
# (src/record/native.rs), with their colours.
MOTION = (
    ["reference", "true", "measured", "+ limit", "- limit"],
    [[44, 160, 44], [220, 220, 220], [31, 119, 180], [214, 39, 40], [214, 39, 40]],
)
TRACKING = (["cross-track (m)", "heading (rad)"], [[31, 119, 180], [255, 127, 14]])
# The time series: (title, channel, series).
PLOTS = [
    ("velocity (m/s)", "/signals/v", MOTION),
    ("acceleration (m/s²)", "/signals/a", MOTION),
    ("jerk (m/s³)", "/signals/j", MOTION),
    ("tracking error", "/signals/tracking", TRACKING),
]


def blueprint(at_end: bool, eye: list[float] | None) -> rrb.Blueprint:
    eye_controls = None
    if eye is not None:
        eye_controls = rrb.EyeControls3D(
            kind=rrb.Eye3DKind.Orbital, position=eye[:3], look_target=eye[3:], eye_up=[0, 0, 1]
        )
    top = rrb.Spatial3DView(
        name="top view",
        origin="/",
        contents=["+ /world/**", "+ /robot/footprint", "+ /robot/track", "+ /plan/path"],
        # Everything in the `world` frame of /tf, z up; the eye starts
        # framed on the scene.
        spatial_information=rrb.SpatialInformation(
            target_frame="world", axes=rr.ViewCoordinates.RIGHT_HAND_Z_UP
        ),
        eye_controls=eye_controls,
    )
    plots = [
        rrb.TimeSeriesView(
            name=title,
            origin=origin,
            overrides={origin: rr.SeriesLines.from_fields(names=names, colors=colors)},
        )
        for title, origin, (names, colors) in PLOTS
    ]
    events = rrb.TextLogView(name="events", origin="/events")
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(top, events, row_shares=[3, 1]),
            rrb.Vertical(*plots),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(
            timeline="message_log_time",
            play_state="following" if at_end else "paused",
        ),
        collapse_panels=True,
    )


def main() -> None:
    args = sys.argv[1:]
    at_end = "--at-end" in args
    args = [a for a in args if a != "--at-end"]
    eye = None
    if "--eye" in args:
        i = args.index("--eye")
        eye = [float(x) for x in args[i + 1].split(",")]
        if len(eye) != 6:
            sys.exit("--eye: six numbers, X,Y,Z,TX,TY,TZ")
        del args[i : i + 2]
    if len(args) not in (1, 2):
        sys.exit(__doc__)
    application_id = args[1] if len(args) == 2 else "itersteer"
    blueprint(at_end, eye).save(application_id, args[0])


if __name__ == "__main__":
    main()
