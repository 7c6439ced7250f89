//! The most each reader reads: a file larger than its limit is refused before it is read
//! ([`IoError::TooLarge`](super::IoError::TooLarge)), and a file that grows while it is read
//! is cut off at the limit and refused the same way.
//!
//! Every reader also refuses what is not a regular file (a FIFO would block, `/dev/zero`
//! would never end) before it opens it.

/// A point cloud: 4 GiB, room for the 100 million points [`crate::synth`] draws at most
/// (1.2 GB as binary `float` PLY, about 3.5 GB as text), and about a sixth of this class of
/// machine's memory (24 GiB), which the parsed points need again.
pub const MAX_CLOUD_BYTES: u64 = 4 << 30;

/// A model file: 256 MiB. Its size is set by its local displacements (three numbers a node,
/// about 70 bytes): room for a 1 900 × 1 900 displacement grid; a model without displacements
/// is under 2 kB.
pub const MAX_MODEL_FILE_BYTES: u64 = 256 << 20;

/// A `fit --trace` file: 1 GiB (a record is under 2 kB for the largest models, so several
/// hundred thousand iterations).
pub const MAX_TRACE_BYTES: u64 = 1 << 30;

/// A `batch` run's `summary.jsonl`, read back to resume it: 1 GiB (a row is under 1 kB, so
/// about a million scans).
pub const MAX_SUMMARY_BYTES: u64 = 1 << 30;
