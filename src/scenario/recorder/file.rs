//! A run recorded into an MCAP file, safely: the file is written under a
//! temporary name and renamed once finished, so a run that cannot open its
//! output never replaces an existing file; a run that fails part-way (a
//! panic in the loop) or is interrupted still gets its summary, indexes and
//! stop reason, so nothing simulated is lost.

use std::any::Any;
use std::io::BufWriter;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::{McapRecorder, Recorder, Ros2Recorder, Tee};
use crate::record::atomic::{commit, temporary_path, write_atomically, OutputError};
use crate::record::ros2::{BagInfo, Distro};
use crate::record::{Discard, Mirror, RecordError, RecordSettings};
use crate::scenario::{run_until, run_with_until, RunOptions, RunSummary};
use crate::steer::Supervisor;
use crate::world::World;

/// Why a recorded run failed.
#[derive(Debug, Error)]
pub enum RecordingError {
    /// The output could not be created, written or renamed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The MCAP writer failed.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The run itself failed part-way; the file holds everything up to then.
    #[error("the run failed at t = {time:.3} s: {reason}; the recording up to then is in {}", path.display())]
    Aborted {
        /// Simulated time of the last recorded message, s.
        time: f64,
        /// What went wrong.
        reason: String,
        /// The finished file.
        path: PathBuf,
    },
}

/// The text a panic carries, for an error message.
pub(crate) fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic with a non-text payload".to_string()
    }
}

fn close(writer: BufWriter<std::fs::File>, tmp: &Path) -> Result<(), OutputError> {
    let write_error = |source| OutputError::Write {
        path: tmp.to_path_buf(),
        source,
    };
    let file = writer
        .into_inner()
        .map_err(|e| write_error(e.into_error()))?;
    file.sync_all().map_err(write_error)
}

/// Runs `world` (see [`run_until`]) into the MCAP file `path`, handing
/// everything to `observer` as well. The directory is created if missing.
pub fn run_to_file(
    world: &World,
    options: RunOptions,
    path: &Path,
    settings: RecordSettings,
    observer: &mut dyn Recorder,
    stop: &dyn Fn() -> bool,
) -> Result<RunSummary, RecordingError> {
    let run = |recorder: &mut dyn Recorder| run_until(world, options, recorder, stop);
    run_to_file_mirrored(world, options, path, settings, None, observer, run)
}

/// [`run_to_file`] with `supervisor` in the loop instead of the one the
/// world selects (see [`run_with`](crate::scenario::run_with)).
#[allow(clippy::too_many_arguments)]
pub fn run_to_file_with(
    world: &World,
    options: RunOptions,
    supervisor: &mut dyn Supervisor,
    path: &Path,
    settings: RecordSettings,
    observer: &mut dyn Recorder,
    stop: &dyn Fn() -> bool,
) -> Result<RunSummary, RecordingError> {
    let run =
        |recorder: &mut dyn Recorder| run_with_until(world, options, supervisor, recorder, stop);
    run_to_file_mirrored(world, options, path, settings, None, observer, run)
}

/// Runs `world` with its recording's messages handed to `mirror` (the live
/// server) as they are written, and into the MCAP file `path` when there is
/// one (as [`run_to_file`]).
pub fn run_mirrored(
    world: &World,
    options: RunOptions,
    path: Option<&Path>,
    settings: RecordSettings,
    mirror: Box<dyn Mirror>,
    observer: &mut dyn Recorder,
    stop: &dyn Fn() -> bool,
) -> Result<RunSummary, RecordingError> {
    let Some(path) = path else {
        let seed = options.seed.unwrap_or(world.spec.sim.seed);
        let mut mcap =
            McapRecorder::new(Discard::default(), world, seed, settings)?.with_mirror(mirror);
        let summary = run_until(world, options, &mut Tee(observer, &mut mcap), stop);
        mcap.finish(&summary)?;
        return Ok(summary);
    };
    let run = |recorder: &mut dyn Recorder| run_until(world, options, recorder, stop);
    run_to_file_mirrored(world, options, path, settings, Some(mirror), observer, run)
}

/// Runs `world` with `run` (the loop, given its recorder) into the MCAP
/// file `path`, handing everything to `observer` as well.
fn run_to_file_mirrored(
    world: &World,
    options: RunOptions,
    path: &Path,
    settings: RecordSettings,
    mirror: Option<Box<dyn Mirror>>,
    observer: &mut dyn Recorder,
    run: impl FnOnce(&mut dyn Recorder) -> RunSummary,
) -> Result<RunSummary, RecordingError> {
    let seed = options.seed.unwrap_or(world.spec.sim.seed);
    let tmp = temporary_path(path)?;
    let file = std::fs::File::create(&tmp).map_err(|source| OutputError::Write {
        path: tmp.clone(),
        source,
    })?;
    let result = (|| -> Result<RunSummary, RecordingError> {
        let mut mcap = McapRecorder::new(BufWriter::new(file), world, seed, settings)?;
        if let Some(mirror) = mirror {
            mcap = mcap.with_mirror(mirror);
        }
        let ran = catch_unwind(AssertUnwindSafe(|| run(&mut Tee(observer, &mut mcap))));
        match ran {
            Ok(summary) => {
                close(mcap.finish(&summary)?, &tmp)?;
                commit(&tmp, path)?;
                Ok(summary)
            }
            Err(payload) => {
                let reason = panic_message(payload.as_ref());
                let time = mcap.last_time();
                close(mcap.abort(&reason)?, &tmp)?;
                commit(&tmp, path)?;
                Err(RecordingError::Aborted {
                    time,
                    reason,
                    path: path.to_path_buf(),
                })
            }
        }
    })();
    if !matches!(result, Ok(_) | Err(RecordingError::Aborted { .. })) {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Runs `world` (see [`run_until`]) into the ROS 2 bag directory `dir`
/// for `distro`: `dir/<name>_0.mcap`, `<name>` the directory's own name,
/// then `dir/metadata.yaml`, each written under a temporary name and
/// renamed when complete (the metadata last, so that a directory with it
/// is a whole bag). Hands everything to `observer` as well.
pub fn run_to_bag(
    world: &World,
    options: RunOptions,
    dir: &Path,
    distro: Distro,
    settings: RecordSettings,
    observer: &mut dyn Recorder,
    stop: &dyn Fn() -> bool,
) -> Result<(RunSummary, BagInfo), RecordingError> {
    let run = |recorder: &mut dyn Recorder| run_until(world, options, recorder, stop);
    run_to_bag_by(
        world,
        options,
        (dir, distro),
        (settings, None),
        observer,
        run,
    )
}

/// [`run_to_bag`] with `supervisor` in the loop instead of the one the
/// world selects.
#[allow(clippy::too_many_arguments)]
pub fn run_to_bag_with(
    world: &World,
    options: RunOptions,
    supervisor: &mut dyn Supervisor,
    dir: &Path,
    distro: Distro,
    settings: RecordSettings,
    observer: &mut dyn Recorder,
    stop: &dyn Fn() -> bool,
) -> Result<(RunSummary, BagInfo), RecordingError> {
    let run =
        |recorder: &mut dyn Recorder| run_with_until(world, options, supervisor, recorder, stop);
    run_to_bag_by(
        world,
        options,
        (dir, distro),
        (settings, None),
        observer,
        run,
    )
}

/// Runs `world` as a ROS 2 bag for `distro` with its messages handed to
/// `mirror` (the live server of `run --live --ros2`) as they are written,
/// and into the bag directory `dir` when there is one (as [`run_to_bag`]).
#[allow(clippy::too_many_arguments)]
pub fn run_mirrored_bag(
    world: &World,
    options: RunOptions,
    dir: Option<&Path>,
    distro: Distro,
    settings: RecordSettings,
    mirror: Box<dyn Mirror>,
    observer: &mut dyn Recorder,
    stop: &dyn Fn() -> bool,
) -> Result<RunSummary, RecordingError> {
    let run = |recorder: &mut dyn Recorder| run_until(world, options, recorder, stop);
    let Some(dir) = dir else {
        let seed = options.seed.unwrap_or(world.spec.sim.seed);
        let sink = Discard::default();
        let mut bag = Ros2Recorder::new(sink, "live_0.mcap", (world, seed), distro, settings)?
            .with_mirror(mirror);
        let summary = run(&mut Tee(observer, &mut bag));
        bag.finish(&summary)?;
        return Ok(summary);
    };
    let mirrored = (settings, Some(mirror));
    run_to_bag_by(world, options, (dir, distro), mirrored, observer, run).map(|(s, _)| s)
}

/// Runs `world` with `run` (the loop, given its recorder) into a bag.
fn run_to_bag_by(
    world: &World,
    options: RunOptions,
    (dir, distro): (&Path, Distro),
    (settings, mirror): (RecordSettings, Option<Box<dyn Mirror>>),
    observer: &mut dyn Recorder,
    run: impl FnOnce(&mut dyn Recorder) -> RunSummary,
) -> Result<(RunSummary, BagInfo), RecordingError> {
    let name = dir
        .file_name()
        .ok_or_else(|| OutputError::NoFileName {
            path: dir.to_path_buf(),
        })?
        .to_string_lossy()
        .to_string();
    let file = format!("{name}_0.mcap");
    let path = dir.join(&file);
    let tmp = temporary_path(&path)?;
    let sink = std::fs::File::create(&tmp).map_err(|source| OutputError::Write {
        path: tmp.clone(),
        source,
    })?;
    let result = (|| -> Result<(RunSummary, BagInfo), RecordingError> {
        let seed = options.seed.unwrap_or(world.spec.sim.seed);
        let sink = BufWriter::new(sink);
        let mut bag = Ros2Recorder::new(sink, &file, (world, seed), distro, settings)?;
        if let Some(mirror) = mirror {
            bag = bag.with_mirror(mirror);
        }
        let ran = catch_unwind(AssertUnwindSafe(|| run(&mut Tee(observer, &mut bag))));
        let (summary, finished) = match ran {
            Ok(summary) => {
                let finished = bag.finish(&summary)?;
                (Ok(summary), finished)
            }
            Err(payload) => {
                let reason = panic_message(payload.as_ref());
                let time = bag.last_time();
                let aborted = RecordingError::Aborted {
                    time,
                    reason: reason.clone(),
                    path: dir.to_path_buf(),
                };
                (Err(aborted), bag.abort(&reason)?)
            }
        };
        let (writer, contents) = finished;
        close(writer, &tmp)?;
        commit(&tmp, &path)?;
        write_atomically(
            &dir.join("metadata.yaml"),
            contents.metadata_yaml().as_bytes(),
        )?;
        summary.map(|s| (s, contents))
    })();
    if !matches!(result, Ok(_) | Err(RecordingError::Aborted { .. })) {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
