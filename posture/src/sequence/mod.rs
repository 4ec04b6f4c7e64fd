//! Reading and writing the depth sequence folder format
//! (`docs/sequence-format.md`):
//!
//! ```text
//! <sequence>/
//!   intrinsics.json     required
//!   depth/000000.png    required: 16-bit greyscale, numbered from 000000, no gaps
//!   background.png      optional: the scene without the person
//!   joints.csv          optional: frame,joint,x,y,z
//!   labels.csv          optional: frame,label
//!   sequence.json       optional: fps, floor, source
//! ```
//!
//! [`Sequence::open`] checks a folder, [`SequenceWriter`] writes one, and
//! [`convert_raw_frames`] turns a folder of raw frames named with a trailing
//! number (for example UR Fall's `fall-01-cam0-d-002.png`) into one. PNGs are
//! decoded and encoded with the `png` crate; JSON with `serde_json`.
//!
//! The format's open points are decided as documented on [`Sequence`].
//!
//! ```
//! use posture::{DepthImage, Intrinsics, Sequence, SequenceMeta, SequenceWriter};
//! # fn main() -> Result<(), posture::Error> {
//! let dir = std::env::temp_dir().join(format!("posture-doc-seq-{}", std::process::id()));
//! # let _ = std::fs::remove_dir_all(&dir);
//! let k = Intrinsics::centered(4, 3, 3.0);
//! let mut w = SequenceWriter::create(&dir, &k, &SequenceMeta { fps: Some(30.0), ..Default::default() })?;
//! w.write_frame(&DepthImage::new(4, 3, vec![1000; 12])?)?;
//! w.finish(None, Some(&[(0, posture::Label::Standing)]))?;
//! let seq = Sequence::open(&dir)?;
//! assert_eq!(seq.frame_count(), 1);
//! assert_eq!(seq.read_frame(0)?.data()[5], 1000);
//! assert_eq!(seq.labels().unwrap()[0], Some(posture::Label::Standing));
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok(()) }
//! ```

mod convert;
mod csv;
mod meta;
mod png_io;
mod reader;
mod writer;

pub use convert::{
    convert_raw_frames, convert_raw_frames_with, convert_urfd_sequence, list_raw_frames,
    read_urfd_labels, urfd_intrinsics, ConvertOptions, ConvertSummary, RawFrame,
};
pub use csv::{
    push_joint_rows, push_label_row, read_joints_csv, read_labels_csv, write_joints_csv,
    write_labels_csv, JOINTS_HEADER, LABELS_HEADER, MAX_COORDINATE,
};
pub use meta::{read_intrinsics, read_meta, write_intrinsics, write_meta, SequenceMeta, FPS_RANGE};
pub use png_io::{
    read_depth_png, read_depth_png_sized, write_depth_png, MAX_PNG_PIXELS, MAX_PNG_SIDE,
};
pub use reader::{frame_file_name, Sequence};
pub use writer::SequenceWriter;
