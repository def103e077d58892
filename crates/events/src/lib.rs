//! TensorBoard event files, written and read without a tensor framework.
//!
//! A training run writes its scalars (loss per iteration, learning rate, each validation's
//! `success`, `spl`, `ndtw`, `distance_to_goal`, each stage's throughput) with an
//! [`EventWriter`] into its run directory; `tensorboard --logdir <runs>` shows them.
//!
//! The format, all of it written here by hand:
//!
//! - A file is a sequence of TFRecords: `u64` length (little-endian), the masked CRC-32C of those
//!   8 bytes, the data, the masked CRC-32C of the data ([`masked_crc32c`]).
//! - Each record's data is a protobuf `tensorflow.Event` ([`Event`]); the first carries
//!   `file_version: "brain.Event:2"` ([`FILE_VERSION`]), the others a `Summary` with one
//!   `Value { tag, simple_value }`.
//!
//! [`read_events`] decodes files back for our own tools and tests; the crate's integration test
//! checks the writer against TensorBoard's own reader (`tools/read_tfevents.py`).
//!
//! Nothing here depends on another sasra crate or on a tensor framework.

mod crc32c;
mod error;
mod proto;
mod reader;
mod record;
mod writer;

pub use crc32c::{crc32c, masked_crc32c};
pub use error::EventsError;
pub use proto::{Event, SummaryValue, What, FILE_VERSION};
pub use reader::{list_event_files, read_event_file, read_events, EventFile};
pub use writer::EventWriter;
