//! What keeps a damaged dataset from being trained on: bounds on what a file may claim, content
//! hashes of the files our writer made, a walk of a dataset folder that never follows a
//! directory link nor opens anything but a regular file, and a range check of every value a
//! policy will see against the dataset's own spread.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::episode::Episode;
use crate::error::DataError;

thread_local! {
    /// Set while `guarded` runs on this thread: its panics are reported as errors, not printed.
    static GUARDED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` (a third-party decoder on untrusted bytes); a panic inside it becomes an error naming
/// `path` instead of ending the program. The panic hook is wrapped once so that such panics are
/// not printed; every other panic is reported as before.
pub fn guarded<T>(path: &Path, f: impl FnOnce() -> Result<T, DataError>) -> Result<T, DataError> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !GUARDED.with(|g| g.get()) {
                previous(info);
            }
        }));
    });
    let was = GUARDED.with(|g| g.replace(true));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    GUARDED.with(|g| g.set(was));
    r.unwrap_or_else(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        Err(DataError::Parquet {
            path: path.to_path_buf(),
            message: format!("malformed file (the decoder stopped: {what})"),
        })
    })
}

/// Largest size of a vector feature (`info.json` `shape`) the reader accepts.
pub const MAX_FEATURE_DIM: usize = 1 << 16;

/// How far outside its bulk a value may lie before it counts as corrupt: `RANGE_FACTOR` times the
/// feature's spread (see [`check_ranges`]).
pub const RANGE_FACTOR: f64 = 1000.0;

/// Largest number of files and folder depth a dataset walk visits.
const MAX_FILES: usize = 100_000;
const MAX_DEPTH: usize = 32;

/// Opens `path` only if it is a regular file (a FIFO or a device would block or never end).
fn open_regular(path: &Path) -> Result<std::fs::File, DataError> {
    let meta = std::fs::metadata(path).map_err(|e| DataError::io(path, e))?;
    if !meta.is_file() {
        return Err(DataError::invalid(path, "is not a regular file"));
    }
    std::fs::File::open(path).map_err(|e| DataError::io(path, e))
}

/// Reads `path` only if it is a regular file.
pub fn read_regular(path: &Path) -> Result<Vec<u8>, DataError> {
    use std::io::Read;
    let mut f = open_regular(path)?;
    let mut buf = Vec::new();
    f.read_to_end(&mut buf).map_err(|e| DataError::io(path, e))?;
    Ok(buf)
}

/// The regular files under `dir`, sorted, relative to it. Directory links are not followed (a
/// `self -> .` link would make the walk endless); links to regular files are; anything else (a
/// FIFO, a socket, a device, a dangling link) is skipped.
pub fn dataset_files(dir: &Path) -> Result<Vec<PathBuf>, DataError> {
    let mut files = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), 0usize)];
    while let Some((d, depth)) = stack.pop() {
        if depth > MAX_DEPTH {
            return Err(DataError::invalid(&d, format!("folders nest deeper than {MAX_DEPTH} levels")));
        }
        for entry in std::fs::read_dir(&d).map_err(|e| DataError::io(&d, e))? {
            let entry = entry.map_err(|e| DataError::io(&d, e))?;
            let path = entry.path();
            let kind = entry.file_type().map_err(|e| DataError::io(&path, e))?;
            if kind.is_dir() {
                stack.push((path, depth + 1));
            } else if kind.is_file() || (kind.is_symlink() && std::fs::metadata(&path).is_ok_and(|m| m.is_file())) {
                files.push(path);
                if files.len() > MAX_FILES {
                    return Err(DataError::invalid(dir, format!("holds more than {MAX_FILES} files")));
                }
            }
        }
    }
    files.sort();
    Ok(files.into_iter().map(|f| f.strip_prefix(dir).map(Path::to_path_buf).unwrap_or(f)).collect())
}

/// SHA-256 over a dataset folder's regular files (relative path, then content, sorted by path).
pub fn fingerprint(dir: &Path) -> Result<String, DataError> {
    let mut h = Sha256::new();
    for rel in dataset_files(dir)? {
        h.update(rel.to_string_lossy().as_bytes());
        h.update(read_regular(&dir.join(&rel))?);
    }
    Ok(format!("{:x}", h.finalize()))
}

/// SHA-256 of one file's content, as hex.
pub fn sha256_file(path: &Path) -> Result<String, DataError> {
    Ok(format!("{:x}", Sha256::digest(read_regular(path)?)))
}

/// The content hashes our writer stores in `info.json` (`tacstyle_sha256`), of the given files
/// under `root`.
pub fn content_hashes(root: &Path, files: &[&str]) -> Result<BTreeMap<String, String>, DataError> {
    files.iter().map(|f| Ok((f.to_string(), sha256_file(&root.join(f))?))).collect()
}

/// Checks the files named in `hashes` against their content (`loaded`: files already read, by
/// path relative to `root`; the others are read here): a flipped byte anywhere in a file our
/// writer made is an error, not silently changed values.
pub fn verify_hashes(
    root: &Path,
    hashes: &BTreeMap<String, String>,
    loaded: &[(&str, Vec<u8>)],
) -> Result<(), DataError> {
    for (rel, want) in hashes {
        let rel_path = Path::new(rel);
        if !rel_path.components().all(|c| matches!(c, std::path::Component::Normal(_))) {
            return Err(DataError::invalid(
                &root.join(crate::INFO_PATH),
                format!("content hash for '{rel}', a path outside the dataset"),
            ));
        }
        let path = root.join(rel_path);
        let got = match loaded.iter().find(|(r, _)| r == rel) {
            Some((_, bytes)) => format!("{:x}", Sha256::digest(bytes)),
            None => sha256_file(&path)?,
        };
        if !got.eq_ignore_ascii_case(want) {
            return Err(DataError::invalid(
                &path,
                format!(
                    "content does not match the SHA-256 recorded in info.json, {want}: the file is damaged or was \
                     changed (remove `tacstyle_sha256` from info.json if the change was deliberate)"
                ),
            ));
        }
    }
    Ok(())
}

/// Cleans up after a dataset write into `parent/name` that was killed: its staging folder
/// (`.NAME.partial-PID`) is removed; a replaced dataset set aside (`.NAME.old-PID`) goes back in
/// place if the new one never arrived, and is removed if it did. Only folders of processes that
/// are gone are touched.
pub fn recover_interrupted_write(parent: &Path, name: &str, dir: &Path) -> Result<(), DataError> {
    let Ok(entries) = std::fs::read_dir(parent) else { return Ok(()) };
    let (partial, old) = (format!(".{name}.partial-"), format!(".{name}.old-"));
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let pid_of = |prefix: &str| file.strip_prefix(prefix).and_then(|p| p.parse::<u32>().ok());
        if let Some(pid) = pid_of(&partial) {
            if pid != std::process::id() && !base::process_alive(pid) {
                std::fs::remove_dir_all(e.path()).map_err(|err| DataError::io(&e.path(), err))?;
            }
        } else if let Some(pid) = pid_of(&old) {
            if pid != std::process::id() && !base::process_alive(pid) {
                if dir.exists() {
                    std::fs::remove_dir_all(e.path()).map_err(|err| DataError::io(&e.path(), err))?;
                } else {
                    std::fs::rename(e.path(), dir).map_err(|err| DataError::io(dir, err))?;
                }
            }
        }
    }
    Ok(())
}

/// The q-quantile (0 ≤ q ≤ 1) of sorted values.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// Checks every value of `feature` (rows per episode from `rows`) against the dataset's own
/// spread: per dimension the bulk is the 0.1 %–99.9 % quantile range (at least three values cut
/// at each end); a value further than
/// `RANGE_FACTOR` × the feature's largest bulk width (at least 1) outside it is corrupt. A
/// 3e38 joint angle is an error naming the file, episode and frame; contact forces that only a few
/// frames show are not (the width is the feature's, not the dimension's).
pub fn check_ranges(
    path: &Path,
    feature: &str,
    names: &[String],
    episodes: &[Episode],
    rows: impl Fn(&Episode) -> &[Vec<f32>],
) -> Result<(), DataError> {
    let dim = episodes.iter().find_map(|e| rows(e).first().map(Vec::len)).unwrap_or(0);
    if dim == 0 {
        return Ok(());
    }
    let mut bulk = Vec::with_capacity(dim);
    for k in 0..dim {
        let mut v: Vec<f64> = episodes.iter().flat_map(|e| rows(e).iter().map(move |r| r[k] as f64)).collect();
        v.sort_by(f64::total_cmp);
        // At least three values cut at each end, so that a few corrupt frames of a small dataset
        // are not themselves the bulk.
        let q = (3.0 / v.len().max(1) as f64).clamp(0.001, 0.5);
        bulk.push((quantile(&v, q), quantile(&v, 1.0 - q)));
    }
    let width = bulk.iter().map(|(lo, hi)| hi - lo).fold(1.0f64, f64::max);
    let margin = RANGE_FACTOR * width;
    for e in episodes {
        for (t, r) in rows(e).iter().enumerate() {
            for (k, &x) in r.iter().enumerate() {
                let (lo, hi) = bulk[k];
                let x = x as f64;
                if x < lo - margin || x > hi + margin {
                    let name = names.get(k).map_or_else(|| format!("{k}"), |n| format!("{k} ({n})"));
                    return Err(DataError::invalid(
                        path,
                        format!(
                            "episode {}, frame {t}: {feature}[{name}] = {x:e} lies far outside the dataset's range for it (its bulk: {lo:.4} … {hi:.4}): a corrupt value",
                            e.index
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}
