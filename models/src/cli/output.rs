//! Output files: a recorded run as CSV and as an SVG plot, written by the rules of [`Output`]:
//! regular files replaced atomically, devices and pipes in place, `-` to standard output.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use plotters::prelude::*;

use super::error::CliError;
use super::scenario::Push;

/// A recorded run with named columns, independent of the model's dimensions:
/// `t, q…, ν…, u…, energy` and, for constrained models, the constraint residual `‖A(q) q̇‖`.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// The model's name in the registry.
    pub model: &'static str,
    /// Names of the coordinates q.
    pub coordinates: Vec<String>,
    /// Which coordinates are angles (rad), the others are lengths (m).
    pub angles: Vec<bool>,
    /// The balancing model's tilt coordinate, plotted on its own.
    pub tilt: Option<usize>,
    /// Names of the velocities ν.
    pub velocities: Vec<String>,
    /// Names of the inputs u: the controller's command plus a push's input-space part.
    pub inputs: Vec<String>,
    /// Which inputs the controller commands; the others are disturbance channels.
    pub controlled: Vec<bool>,
    /// The scripted push, if any (plotted as the disturbance where no input carries it alone).
    pub push: Option<Push>,
    /// Whether the rows carry a constraint-residual column.
    pub constrained: bool,
    /// One row per sample: `t, q…, ν…, u…, energy[, residual]`.
    pub rows: Vec<Vec<f64>>,
}

impl Trajectory {
    /// The CSV header's column names, in row order.
    pub fn columns(&self) -> Vec<String> {
        let mut columns = vec!["t".to_string()];
        columns.extend(self.coordinates.iter().cloned());
        columns.extend(self.velocities.iter().cloned());
        columns.extend(self.inputs.iter().cloned());
        columns.push("energy".to_string());
        if self.constrained {
            columns.push("constraint_residual".to_string());
        }
        columns
    }

    /// The run as CSV: `comments`, each on a line of its own after `# ` (what was run and how;
    /// most CSV readers skip them, e.g. pandas' `comment="#"`, numpy's `loadtxt`), a header,
    /// then one line per sample, numbers in Rust's shortest round-trip form (`NaN` where the
    /// controller could not be evaluated).
    pub fn to_csv(&self, comments: &[String]) -> String {
        let mut out = String::new();
        for comment in comments {
            for line in comment.lines() {
                let _ = writeln!(out, "# {line}");
            }
        }
        out.push_str(&self.columns().join(","));
        out.push('\n');
        for row in &self.rows {
            for (i, x) in row.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                let _ = write!(out, "{x:?}");
            }
            out.push('\n');
        }
        out
    }

    /// The run as an SVG document, drawn by [`plot::draw`](super::plot::draw): one panel per
    /// physical quantity against time, a run that ended early at `stop = (t, why)` marked on
    /// every panel. A long run is thinned for the plot (never for the CSV) by [`thin`], so the
    /// file stays small while every peak stays visible.
    ///
    /// # Errors
    /// A message if plotters fails (it should not: it draws into a string).
    pub fn to_svg(&self, stop: Option<(f64, &str)>) -> Result<String, String> {
        let mut svg = String::new();
        {
            let root =
                SVGBackend::with_string(&mut svg, super::plot::size(self)).into_drawing_area();
            super::plot::draw(self, stop, &root)?;
        }
        Ok(svg)
    }

    /// The same plot as a PNG image (RGB, 8 bit), text drawn with the embedded font.
    ///
    /// # Errors
    /// A message if plotters or the PNG encoder fails (neither should: both work in memory).
    pub fn to_png(&self, stop: Option<(f64, &str)>) -> Result<Vec<u8>, String> {
        let (width, height) = super::plot::size(self);
        let mut pixels = vec![0u8; width as usize * height as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
            super::plot::draw(self, stop, &root)?;
        }
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(&pixels).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
        Ok(out)
    }
}

/// Series longer than twice this are thinned for the plot: one bucket of consecutive samples per
/// this many, drawn by its extremes.
// pub for the tests in models/tests/suite/cli_output.rs
#[doc(hidden)]
pub const PLOT_BUCKETS: usize = 1500;

/// The finite points `(t, y)` of a series, at most about `2 × PLOT_BUCKETS`: beyond that, the
/// samples are cut into `PLOT_BUCKETS` runs of consecutive ones and each is drawn by its smallest
/// and largest value in time order, so a line through them covers every peak that the full series
/// has, at a fraction of the size (a 10⁶-sample run would otherwise make a 200 MB SVG).
// pub for the tests in models/tests/suite/cli_output.rs
#[doc(hidden)]
pub fn thin(time: &[f64], ys: &[f64]) -> Vec<(f64, f64)> {
    let finite: Vec<(f64, f64)> =
        time.iter().zip(ys).filter(|(_, y)| y.is_finite()).map(|(&t, &y)| (t, y)).collect();
    if finite.len() <= 2 * PLOT_BUCKETS {
        return finite;
    }
    let size = finite.len().div_ceil(PLOT_BUCKETS);
    let mut points = Vec::with_capacity(2 * PLOT_BUCKETS + 2);
    for bucket in finite.chunks(size) {
        let by_value = |a: &&(f64, f64), b: &&(f64, f64)| a.1.total_cmp(&b.1);
        let (low, high) =
            (bucket.iter().min_by(by_value).copied(), bucket.iter().max_by(by_value).copied());
        if let (Some(low), Some(high)) = (low, high) {
            let (first, second) = if low.0 <= high.0 { (low, high) } else { (high, low) };
            points.push(first);
            if second != first {
                points.push(second);
            }
        }
    }
    if let (Some(&last), Some(&end)) = (points.last(), finite.last()) {
        if last != end {
            points.push(end);
        }
    }
    points
}

/// `[lo, hi]` covering every finite value with a 5% margin, never empty.
pub(super) fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if lo > hi {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * lo.abs().max(hi.abs())).max(1e-12);
    (lo - pad, hi + pad)
}

/// An output named on the command line, checked before the run and written after it.
///
/// The rules, by what the path names when the run starts:
///
/// - `-`: standard output, written in place (the summary then goes to standard error, so the two
///   never mix);
/// - a regular file, or nothing yet: replaced atomically. A temporary file `.NAME.PID.tmp` is
///   created next to it before the run (so a directory that cannot be written to fails before
///   the work, not after), filled, flushed to disk, given the old file's permissions and renamed
///   over it. A reader never sees half a file; a failure or a signal (SIGINT, SIGTERM, SIGHUP)
///   removes the temporary file and leaves any earlier file untouched;
/// - a symbolic link: followed, and the file it points to is written by these rules (the link
///   stays a link); a link to nothing is refused;
/// - a device, a named pipe or a socket: opened for writing and written in place, never
///   truncated, removed or replaced (`/dev/null` stays a device; a pipe's reader gets the data);
/// - a directory, a read-only file, or a path whose directory does not exist: refused. A file
///   this process may not open for writing, or a directory it may not create the temporary file
///   in, fails before the run with the OS error.
#[derive(Debug)]
pub struct Output {
    /// The option that named it, for messages (`--csv`).
    option: &'static str,
    /// The path as the user wrote it.
    path: PathBuf,
    destination: Destination,
    /// What it is, to tell two names of one file apart from two files.
    identity: Identity,
}

#[derive(Debug)]
enum Destination {
    Stdout,
    /// A regular file or a new one: `target` (the path with symbolic links resolved) is replaced
    /// by `temporary`, which exists from [`Output::prepare`] until [`Output::write`].
    Replace {
        target: PathBuf,
        temporary: PathBuf,
        file: Option<std::fs::File>,
    },
    /// A device, pipe or socket, opened only when written.
    InPlace {
        target: PathBuf,
    },
}

/// Which file a path names: a device and inode for an existing file, the canonical path for one
/// that does not exist yet, or standard output.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Identity {
    Stdout,
    /// `(device, inode, is a character device)`.
    Inode(u64, u64, bool),
    New(PathBuf),
}

/// Temporary files of outputs not yet renamed into place. The signal thread removes them before
/// the process dies; the main thread holds the lock across each rename, so a signal never
/// removes a file while it is being renamed, and never misses one that is not.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Makes SIGINT, SIGTERM and SIGHUP remove the outputs' temporary files, then end the process
/// by that signal's default action (so a shell sees status 130 for Ctrl-C, as for any other
/// program). Installing it twice is harmless.
///
/// # Errors
/// [`CliError::Failed`] if the handler cannot be installed.
pub fn remove_temporary_files_on_signal() -> Result<(), CliError> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();
    let installed = INSTALLED.get_or_init(|| {
        let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])
            .map_err(|e| e.to_string())?;
        std::thread::spawn(move || {
            if let Some(signal) = signals.forever().next() {
                // The guard lives until the process ends: no rename can start after the removal.
                let files = pending();
                for path in files.iter() {
                    let _ = std::fs::remove_file(path);
                }
                let _ = signal_hook::low_level::emulate_default_handler(signal);
                std::process::exit(128 + signal);
            }
        });
        Ok(())
    });
    installed
        .clone()
        .map_err(|e| CliError::failed(format!("cannot install the handler of Ctrl-C: {e}")))
}

impl Output {
    /// Checks `path` (named by `option`) by the rules of [`Output`] and, for a file that is
    /// replaced, creates its temporary file.
    ///
    /// # Errors
    /// [`CliError::Input`] for a path the rules refuse; [`CliError::Failed`] with the OS error if
    /// the temporary file cannot be created.
    pub fn prepare(option: &'static str, path: &Path) -> Result<Self, CliError> {
        let refuse = |why: String| CliError::input(format!("{option} {}: {why}", path.display()));
        if path.as_os_str() == "-" {
            return Ok(Self {
                option,
                path: path.to_path_buf(),
                destination: Destination::Stdout,
                identity: Identity::Stdout,
            });
        }
        let target = match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).map_err(|_| {
                refuse(
                    "is a symbolic link to a file that does not exist (name the file itself)"
                        .into(),
                )
            })?,
            _ => path.to_path_buf(),
        };
        let dir = directory(&target);
        if !dir.is_dir() {
            return Err(refuse(format!("directory `{}` does not exist", dir.display())));
        }
        let identity = identity(&target)
            .ok_or_else(|| refuse("is not a file name (name a file, or `-`)".into()))?;
        let destination = match std::fs::metadata(&target) {
            Ok(m) if m.is_dir() => return Err(refuse("is a directory".into())),
            Ok(m) if m.is_file() && m.permissions().readonly() => {
                return Err(refuse("is read-only; make it writable or choose another file".into()))
            }
            Ok(m) if !m.is_file() => Destination::InPlace { target },
            result => {
                // Replace only a file this process could have written in place: a directory
                // that others may write to would let the rename replace someone else's file.
                if result.is_ok() {
                    std::fs::OpenOptions::new().write(true).open(&target).map_err(|e| {
                        CliError::failed(format!("cannot write `{}`: {e}", path.display()))
                    })?;
                }
                let (temporary, file) = create_temporary(&target).map_err(|e| {
                    CliError::failed(format!("cannot write `{}`: {e}", path.display()))
                })?;
                Destination::Replace { target, temporary, file: Some(file) }
            }
        };
        Ok(Self { option, path: path.to_path_buf(), destination, identity })
    }

    /// The path as written, for messages.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether this output is standard output.
    pub fn is_stdout(&self) -> bool {
        matches!(self.destination, Destination::Stdout)
    }

    /// Refuses two outputs, or an output and an input, that are the same file (a character
    /// device such as `/dev/null` excepted: writing it twice loses nothing).
    ///
    /// # Errors
    /// [`CliError::Input`] naming both options.
    pub fn check_distinct(&self, other: &Self) -> Result<(), CliError> {
        if self.identity == other.identity && !matches!(self.identity, Identity::Inode(_, _, true))
        {
            return Err(CliError::input(format!(
                "{} {} and {} {} are the same file; name two different files",
                self.option,
                self.path.display(),
                other.option,
                other.path.display()
            )));
        }
        Ok(())
    }

    /// Refuses an output that is the input file `path`, named by `option`.
    ///
    /// # Errors
    /// [`CliError::Input`] naming both options.
    pub fn check_not_input(&self, option: &str, path: &Path) -> Result<(), CliError> {
        if identity(path).is_some_and(|i| i == self.identity && matches!(i, Identity::Inode(..))) {
            return Err(CliError::input(format!(
                "{} {} would overwrite the input {option} {}; write to another file",
                self.option,
                self.path.display(),
                path.display()
            )));
        }
        Ok(())
    }

    /// Writes `contents` by the rules of [`Output`].
    ///
    /// # Errors
    /// [`CliError::Failed`] with the path (or "standard output") and the OS error; the temporary
    /// file is removed and an earlier file at the path is left as it was.
    pub fn write(mut self, contents: &[u8]) -> Result<(), CliError> {
        let shown = self.path.display().to_string();
        let failed = |e: std::io::Error| CliError::failed(format!("cannot write `{shown}`: {e}"));
        match &mut self.destination {
            Destination::Stdout => write_stdout(contents),
            Destination::InPlace { target } => {
                let mut file =
                    std::fs::OpenOptions::new().write(true).open(&*target).map_err(failed)?;
                file.write_all(contents).and_then(|()| file.flush()).map_err(failed)
            }
            Destination::Replace { target, temporary, file } => {
                let Some(mut file) = file.take() else {
                    return Err(CliError::failed(format!(
                        "internal error: `{shown}` written twice"
                    )));
                };
                let permissions = std::fs::metadata(&*target).ok().map(|m| m.permissions());
                let filled = (|| {
                    file.write_all(contents)?;
                    if let Some(p) = permissions {
                        file.set_permissions(p)?;
                    }
                    file.sync_all()
                })();
                drop(file);
                filled.map_err(failed)?;
                let mut files = pending();
                let renamed = std::fs::rename(&*temporary, &*target);
                if renamed.is_ok() {
                    files.retain(|p| p != temporary);
                }
                renamed.map_err(failed)
            }
        }
    }
}

impl Drop for Output {
    /// Removes a temporary file that was never renamed into place (the run failed, or writing
    /// did).
    fn drop(&mut self) {
        if let Destination::Replace { temporary, .. } = &self.destination {
            let mut files = pending();
            if let Some(i) = files.iter().position(|p| p == temporary) {
                let _ = std::fs::remove_file(temporary);
                files.remove(i);
            }
        }
    }
}

/// Creates `.NAME.PID.tmp` (or `.NAME.PID.K.tmp` if that exists) next to `target`, registered
/// for removal on a signal.
fn create_temporary(target: &Path) -> std::io::Result<(PathBuf, std::fs::File)> {
    let name = target
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"))?;
    let mut files = pending();
    for k in 0..100 {
        let mut temporary_name = std::ffi::OsString::from(".");
        temporary_name.push(name);
        temporary_name.push(format!(".{}", std::process::id()));
        if k > 0 {
            temporary_name.push(format!(".{k}"));
        }
        temporary_name.push(".tmp");
        let temporary = directory(target).join(temporary_name);
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&temporary) {
            Ok(file) => {
                files.push(temporary.clone());
                return Ok((temporary, file));
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::new(std::io::ErrorKind::AlreadyExists, "no free temporary file name"))
}

/// Which file `path` names, following symbolic links; `None` if neither it nor its directory
/// can be resolved.
fn identity(path: &Path) -> Option<Identity> {
    use std::os::unix::fs::{FileTypeExt, MetadataExt};
    if let Ok(m) = std::fs::metadata(path) {
        return Some(Identity::Inode(m.dev(), m.ino(), m.file_type().is_char_device()));
    }
    let dir = std::fs::canonicalize(directory(path)).ok()?;
    Some(Identity::New(dir.join(path.file_name()?)))
}

fn directory(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes `contents` to standard output and flushes it.
///
/// # Errors
/// [`CliError::Failed`] "cannot write standard output" with the OS error (a full disk, a closed
/// pipe).
pub fn write_stdout(contents: &[u8]) -> Result<(), CliError> {
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(contents)
        .and_then(|()| stdout.flush())
        .map_err(|e| CliError::failed(format!("cannot write standard output: {e}")))
}
