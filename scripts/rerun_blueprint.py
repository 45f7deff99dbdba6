"""Writes itersteer's default Rerun blueprint (an .rbl file).

Usage: python scripts/rerun_blueprint.py OUT.rbl [APPLICATION_ID] [--at-end]

APPLICATION_ID defaults to `itersteer`, the id `rerun mcap convert
--application-id itersteer` gives a recording. With --at-end the viewer opens
on the end of the run instead of its start.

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


def blueprint(at_end: bool) -> rrb.Blueprint:
    top = rrb.Spatial3DView(
        name="top view",
        origin="/",
        contents=["+ /world/**", "+ /robot/footprint", "+ /robot/track", "+ /plan/path"],
        # Everything in the `world` frame of /tf, z up; the eye starts
        # framed on the scene.
        spatial_information=rrb.SpatialInformation(
            target_frame="world", axes=rr.ViewCoordinates.RIGHT_HAND_Z_UP
        ),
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
    args = [a for a in sys.argv[1:] if a != "--at-end"]
    if len(args) not in (1, 2):
        sys.exit(__doc__)
    application_id = args[1] if len(args) == 2 else "itersteer"
    blueprint("--at-end" in sys.argv).save(application_id, args[0])


if __name__ == "__main__":
    main()
