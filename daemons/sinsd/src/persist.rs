//! The state file of a daemon (`state_file` in its config). Only in real time: a
//! lockstep replay must start from its configuration alone, or it would not be
//! reproducible.
//!
//! Layout (format 1; all integers little-endian; docs/formats.md, "State files"):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `SINSDSTF` |
//! | 8 | 4 | kind: `INTG` (integrator), `ESTM` (estimator) ([`Persisted::KIND`]) |
//! | 12 | 2 | layout version of the kind ([`Persisted::VERSION`]) |
//! | 14 | 2 | reserved, 0 |
//! | 16 | 4 | payload length n |
//! | 20 | n | payload: the struct in postcard |
//! | 20 + n | 4 | CRC-32 (IEEE, `crc32fast`) of bytes 0 .. 20 + n |
//!
//! Written atomically: a temporary file beside it (`<file>.tmp`, mode 0600),
//! fsync, rename over the file, fsync of the directory — after a power loss the
//! file is the previous state or the new one, never a torn mix (the rename is
//! durable only once the directory is synced).
//!
//! Read strictly ([`read`]): a file of another kind or version, a bad magic (a
//! bare postcard file of the releases before format 1), a wrong length or CRC, or
//! a payload that does not decode is refused with a [`StateFileError`] naming the
//! file and what is wrong. A daemon ([`load`]) then logs the error, moves the
//! file aside (`<file>.rejected-<unix time>`, for the engineer to inspect: the
//! next save would overwrite it) and starts as without a state file.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};

use pipeline::persist::Persisted;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// The first eight bytes of every state file.
pub const MAGIC: [u8; 8] = *b"SINSDSTF";
/// Bytes before the payload.
pub const HEADER_LEN: usize = 20;
/// Bytes after the payload (the CRC).
pub const TRAILER_LEN: usize = 4;

/// Why a state file was refused.
#[derive(Debug, thiserror::Error)]
pub enum StateFileError {
    /// The file could not be read.
    #[error("state file {file}: cannot be read: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// No magic: not a state file, or one of a release before format 1.
    #[error(
        "state file {file}: not a sinsd state file (no `SINSDSTF` magic; a bare postcard file of a release before state file format 1?)"
    )]
    NoMagic {
        /// The file.
        file: PathBuf,
    },
    /// A state file of another daemon.
    #[error("state file {file}: holds a `{found}` state, this daemon reads `{expected}`")]
    Kind {
        /// The file.
        file: PathBuf,
        /// The kind in the file.
        found: String,
        /// The kind expected.
        expected: String,
    },
    /// Another layout version (an upgrade or a downgrade).
    #[error(
        "state file {file}: `{kind}` layout version {found}, this release reads version {expected} only (written by another release)"
    )]
    Version {
        /// The file.
        file: PathBuf,
        /// The kind.
        kind: String,
        /// The version in the file.
        found: u16,
        /// The version this release reads.
        expected: u16,
    },
    /// Shorter or longer than its header says (a torn write).
    #[error("state file {file}: {len} bytes, its header says {expected} (truncated or torn)")]
    Length {
        /// The file.
        file: PathBuf,
        /// Its length.
        len: usize,
        /// The length the header gives.
        expected: usize,
    },
    /// The CRC does not match (damaged on disk).
    #[error("state file {file}: CRC {stored:#010x} stored, {computed:#010x} computed (damaged)")]
    Crc {
        /// The file.
        file: PathBuf,
        /// The CRC in the file.
        stored: u32,
        /// The CRC of its bytes.
        computed: u32,
    },
    /// A correct frame whose payload is longer than the struct (another layout
    /// under the same version: a defective release).
    #[error("state file {file}: payload of `{kind}` has {extra} bytes past the struct (another layout)")]
    Trailing {
        /// The file.
        file: PathBuf,
        /// The kind.
        kind: String,
        /// Bytes left over.
        extra: usize,
    },
    /// A correct frame whose payload does not decode (written by a defective release).
    #[error("state file {file}: payload does not decode as `{kind}` version {version}: {source}")]
    Decode {
        /// The file.
        file: PathBuf,
        /// The kind.
        kind: String,
        /// The version.
        version: u16,
        /// The decoder's error.
        source: postcard::Error,
    },
}

/// The bytes of a state file holding `state`.
///
/// # Errors
/// The state cannot be encoded (postcard), or is larger than 4 GiB.
pub fn encode<T: Serialize + Persisted>(state: &T) -> anyhow::Result<Vec<u8>> {
    let payload = postcard::to_stdvec(state)?;
    let len =
        u32::try_from(payload.len()).map_err(|_| anyhow::anyhow!("state of {} bytes", payload.len()))?;
    let mut bytes = Vec::with_capacity(HEADER_LEN + payload.len() + TRAILER_LEN);
    bytes.extend_from_slice(&MAGIC);
    bytes.extend_from_slice(&T::KIND);
    bytes.extend_from_slice(&T::VERSION.to_le_bytes());
    bytes.extend_from_slice(&0u16.to_le_bytes());
    bytes.extend_from_slice(&len.to_le_bytes());
    bytes.extend_from_slice(&payload);
    let crc = crc32fast::hash(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    Ok(bytes)
}

/// The state in `bytes` (the content of `file`, named in the errors).
///
/// # Errors
/// Every way the bytes are not a state file of `T` (module doc).
pub fn decode<T: DeserializeOwned + Persisted>(file: &Path, bytes: &[u8]) -> Result<T, StateFileError> {
    let file = || file.to_path_buf();
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(StateFileError::NoMagic { file: file() });
    }
    if bytes.len() < HEADER_LEN {
        return Err(StateFileError::Length {
            file: file(),
            len: bytes.len(),
            expected: HEADER_LEN + TRAILER_LEN,
        });
    }
    let kind = &bytes[8..12];
    if kind != T::KIND {
        return Err(StateFileError::Kind {
            file: file(),
            found: String::from_utf8_lossy(kind).into_owned(),
            expected: kind_name::<T>(),
        });
    }
    let version = u16::from_le_bytes([bytes[12], bytes[13]]);
    if version != T::VERSION {
        return Err(StateFileError::Version {
            file: file(),
            kind: kind_name::<T>(),
            found: version,
            expected: T::VERSION,
        });
    }
    let n = u32::from_le_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]) as usize;
    let expected = HEADER_LEN.saturating_add(n).saturating_add(TRAILER_LEN);
    if bytes.len() != expected {
        return Err(StateFileError::Length { file: file(), len: bytes.len(), expected });
    }
    let body = &bytes[..HEADER_LEN + n];
    let tail = &bytes[HEADER_LEN + n..];
    let stored = u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    let computed = crc32fast::hash(body);
    if stored != computed {
        return Err(StateFileError::Crc { file: file(), stored, computed });
    }
    let payload = &bytes[HEADER_LEN..HEADER_LEN + n];
    match postcard::take_from_bytes::<T>(payload) {
        Ok((state, [])) => Ok(state),
        Ok((_, rest)) => {
            Err(StateFileError::Trailing { file: file(), kind: kind_name::<T>(), extra: rest.len() })
        }
        Err(source) => Err(StateFileError::Decode { file: file(), kind: kind_name::<T>(), version, source }),
    }
}

fn kind_name<T: Persisted>() -> String {
    String::from_utf8_lossy(&T::KIND).into_owned()
}

/// The temporary file a save writes before renaming it over `path`.
#[must_use]
pub fn temp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(std::ffi::OsStr::to_os_string).unwrap_or_default();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Write `state` to `path` atomically and durably (module doc).
///
/// # Errors
/// The state cannot be encoded, or a file operation fails (named with its file).
pub fn save<T: Serialize + Persisted>(path: &Path, state: &T) -> anyhow::Result<()> {
    save_with(path, state, true)
}

/// [`save`], with the two fsyncs only if `durable`. Without them the file
/// survives a crash of the process (the page cache keeps the temporary file and
/// the rename is atomic) but perhaps not a power loss: the integrator saves after
/// each filter epoch and correction without, once a second with (a fsync on a
/// busy disk can take tens of milliseconds, on the 100 Hz path). A file torn by a
/// power loss is refused by its length or CRC, never decoded.
///
/// # Errors
/// As [`save`].
pub fn save_with<T: Serialize + Persisted>(path: &Path, state: &T, durable: bool) -> anyhow::Result<()> {
    let bytes = encode(state)?;
    let tmp = temp_path(path);
    let io = |what: &str, f: &Path, e: std::io::Error| anyhow::anyhow!("{what} {}: {e}", f.display());
    {
        let mut f = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .mode(0o600)
            .open(&tmp)
            .map_err(|e| io("creating", &tmp, e))?;
        f.write_all(&bytes).map_err(|e| io("writing", &tmp, e))?;
        if durable {
            f.sync_all().map_err(|e| io("syncing", &tmp, e))?;
        }
    }
    std::fs::rename(&tmp, path)
        .map_err(|e| anyhow::anyhow!("renaming {} to {}: {e}", tmp.display(), path.display()))?;
    if !durable {
        return Ok(());
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    File::open(dir).and_then(|d| d.sync_all()).map_err(|e| io("syncing the directory", dir, e))?;
    Ok(())
}

/// Wall time between two durable saves of a daemon ([`DurableEvery`]).
pub const DURABLE_EVERY: std::time::Duration = std::time::Duration::from_secs(1);

/// Chooses which saves are durable: at most one per [`DURABLE_EVERY`] of wall
/// time, so that a fast replay (30×: 30 saves a second) does not fsync twice per
/// save on the daemon's path (a fsync on a busy disk takes milliseconds to tens of
/// them); every save is crash-safe ([`save_with`]).
#[derive(Debug, Default)]
pub struct DurableEvery {
    last: Option<std::time::Instant>,
}

impl DurableEvery {
    /// Save `state` to `path`, durably if the last durable save is old enough.
    ///
    /// # Errors
    /// As [`save`].
    pub fn save<T: Serialize + Persisted>(&mut self, path: &Path, state: &T) -> anyhow::Result<()> {
        let now = std::time::Instant::now();
        let durable = self.last.is_none_or(|l| now.duration_since(l) >= DURABLE_EVERY);
        save_with(path, state, durable)?;
        if durable {
            self.last = Some(now);
        }
        Ok(())
    }
}

/// Read the state of `path` without touching it: `Ok(None)` if there is none.
///
/// # Errors
/// The file exists but cannot be read or is refused (module doc).
pub fn read<T: DeserializeOwned + Persisted>(path: &Path) -> Result<Option<T>, StateFileError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(StateFileError::Io { file: path.to_path_buf(), source }),
    };
    decode(path, &bytes).map(Some)
}

/// A daemon's start: the state of `path`, or `None` if there is none or it is
/// refused — then the error is logged, the file moved aside (`<file>.rejected-<unix
/// time>`) and the daemon starts as without a state file.
#[must_use]
pub fn load<T: DeserializeOwned + Persisted>(path: &Path) -> Option<T> {
    match read(path) {
        Ok(state) => state,
        Err(e) => {
            match set_aside(path) {
                Ok(aside) => tracing::error!(
                    kept_as = %aside.display(),
                    "{e}; refused and kept aside, starting as without a state file"
                ),
                Err(err) => tracing::error!(
                    "{e}; refused, starting as without a state file (could not move it aside: {err})"
                ),
            }
            None
        }
    }
}

/// Move a refused state file aside; the new name.
///
/// # Errors
/// The rename fails.
pub fn set_aside(path: &Path) -> std::io::Result<PathBuf> {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let mut name = path.file_name().map(std::ffi::OsStr::to_os_string).unwrap_or_default();
    name.push(format!(".rejected-{secs}"));
    let aside = path.with_file_name(name);
    std::fs::rename(path, &aside)?;
    Ok(aside)
}

#[cfg(test)]
mod tests;
