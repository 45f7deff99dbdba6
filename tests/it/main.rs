//! The integration tests, one module per behaviour area, linked into one
//! binary: one link of the crate and its dependencies instead of one per
//! file (see `.ci/run` for the timing it buys).

mod common;

mod asymmetric_limits;
mod book;
mod bracket_hint;
mod certified_search;
mod cli_check;
mod cli_diff;
mod cli_inspect;
mod cli_plan;
mod cli_run;
mod closed_loop;
mod compare;
mod continuous_limit;
mod continuous_oracle;
mod criteria;
mod dashboard;
mod distributions;
mod estimator;
mod examples;
mod falsify;
mod foxglove_layout;
mod golden_recordings;
mod independent_reader;
mod jerk_structure;
mod live;
mod loop_stability;
mod mcap_recording;
mod obstacle_geometry;
mod outside_limits;
mod paper_examples;
mod path_geometry;
mod planner_crate;
mod planner_errors;
mod planner_properties;
mod plots;
mod regression;
mod replanning;
mod report;
mod rerun_viewer;
mod rest_to_rest_oracle;
mod road_plans;
mod runs_table;
mod slurm;
mod stats_scipy;
mod step_gap;
mod supervisors;
mod sweep;
mod topp_bound;
mod verdicts;
mod windowed_legs;
mod world_files;
mod world_fuzz;
mod world_overrides;
