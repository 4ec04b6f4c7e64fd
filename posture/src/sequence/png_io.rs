//! 16-bit greyscale PNG depth images, read and written with the `png` crate
//! (image-rs), the reference pure-Rust PNG codec.

use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom};
use std::path::Path;

use crate::{DepthImage, Error};

fn png_error(path: &Path, reason: impl Into<String>) -> Error {
    Error::Png {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// The largest image side [`read_depth_png`] decodes, pixels.
pub const MAX_PNG_SIDE: u32 = 16_384;
/// The most pixels [`read_depth_png`] decodes (an 8192x8192 frame, 128 MiB).
pub const MAX_PNG_PIXELS: u64 = 8192 * 8192;

/// Reads a depth frame: a 16-bit greyscale PNG (0 = no reading), any size up
/// to [`MAX_PNG_SIDE`] a side and [`MAX_PNG_PIXELS`] in all.
///
/// Any other kind of PNG (8-bit, RGB, palette, with an alpha channel) is an
/// [`Error::Png`] naming the file and what it holds; a missing or unreadable
/// file is an [`Error::Io`]. Interlaced files are accepted; of an animated PNG
/// only the default image is read. The size is read from the header and
/// checked before any pixel buffer is allocated.
pub fn read_depth_png(path: &Path) -> Result<DepthImage, Error> {
    read_depth_png_sized(path, None)
}

/// [`read_depth_png`] for an image that must be `expected` = (width, height):
/// a header giving another size is an [`Error::FrameSize`], found before
/// anything is decoded (a header claiming 30000x30000 costs nothing).
pub fn read_depth_png_sized(
    path: &Path,
    expected: Option<(u32, u32)>,
) -> Result<DepthImage, Error> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let mut file = BufReader::new(file);
    if let Some((width, height)) = header_size(path, &mut file)? {
        check_size(path, width, height, expected)?;
    }
    let decoder = png::Decoder::new(file);
    let mut reader = decoder
        .read_info()
        .map_err(|e| png_error(path, e.to_string()))?;
    let (color, depth, width, height) = {
        let info = reader.info();
        (info.color_type, info.bit_depth, info.width, info.height)
    };
    check_size(path, width, height, expected)?;
    if color != png::ColorType::Grayscale || depth != png::BitDepth::Sixteen {
        return Err(png_error(
            path,
            format!(
                "not a 16-bit greyscale depth image: it is {}-bit {color:?}",
                depth as u8
            ),
        ));
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| png_error(path, "image too large to decode"))?;
    let mut buf = vec![0u8; size];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| png_error(path, e.to_string()))?;
    let (width, height) = (frame.width, frame.height);
    let bytes = &buf[..frame.buffer_size()];
    let row_bytes = frame.line_size;
    let row_used = width as usize * 2;
    if row_bytes < row_used {
        return Err(png_error(path, "truncated image data"));
    }
    let mut data = Vec::with_capacity(width as usize * height as usize);
    for row in bytes.chunks_exact(row_bytes).take(height as usize) {
        data.extend(
            row[..row_used]
                .chunks_exact(2)
                .map(|b| u16::from_be_bytes([b[0], b[1]])),
        );
    }
    DepthImage::new(width, height, data).map_err(|_| png_error(path, "truncated image data"))
}

/// The size in the IHDR chunk that opens every PNG, read from the first 24
/// bytes without decoding anything (`None` when they are not a PNG
/// signature and an IHDR: the decoder then says what is wrong). The reader
/// is left at the start of the file.
fn header_size(path: &Path, file: &mut BufReader<File>) -> Result<Option<(u32, u32)>, Error> {
    const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];
    let mut head = [0u8; 24];
    let mut got = 0;
    while got < head.len() {
        match file.read(&mut head[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(Error::io(path, e)),
        }
    }
    file.seek(SeekFrom::Start(0))
        .map_err(|e| Error::io(path, e))?;
    if got < head.len() || head[..8] != SIGNATURE || &head[12..16] != b"IHDR" {
        return Ok(None);
    }
    let word = |at: usize| u32::from_be_bytes([head[at], head[at + 1], head[at + 2], head[at + 3]]);
    Ok(Some((word(16), word(20))))
}

/// Checks an image size against the expected one and the limits.
fn check_size(
    path: &Path,
    width: u32,
    height: u32,
    expected: Option<(u32, u32)>,
) -> Result<(), Error> {
    if let Some((ew, eh)) = expected.filter(|&e| e != (width, height)) {
        return Err(Error::FrameSize {
            path: path.to_path_buf(),
            width,
            height,
            expected_width: ew,
            expected_height: eh,
        });
    }
    if width > MAX_PNG_SIDE
        || height > MAX_PNG_SIDE
        || u64::from(width) * u64::from(height) > MAX_PNG_PIXELS
    {
        return Err(png_error(
            path,
            format!(
                "{width}x{height} is larger than a depth frame can be \
                 ({MAX_PNG_SIDE} a side, {MAX_PNG_PIXELS} pixels at most)"
            ),
        ));
    }
    Ok(())
}

/// Writes a depth frame as a 16-bit greyscale PNG (fast DEFLATE setting:
/// depth frames are written far more often than they are archived).
pub fn write_depth_png(path: &Path, img: &DepthImage) -> Result<(), Error> {
    let file = File::create(path).map_err(|e| Error::io(path, e))?;
    let mut encoder = png::Encoder::new(BufWriter::new(file), img.width(), img.height());
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Sixteen);
    encoder.set_compression(png::Compression::Fast);
    let mut writer = encoder.write_header().map_err(|e| encode_error(path, e))?;
    let mut bytes = Vec::with_capacity(img.data().len() * 2);
    for v in img.data() {
        bytes.extend_from_slice(&v.to_be_bytes());
    }
    writer
        .write_image_data(&bytes)
        .map_err(|e| encode_error(path, e))?;
    writer.finish().map_err(|e| encode_error(path, e))
}

fn encode_error(path: &Path, e: png::EncodingError) -> Error {
    match e {
        png::EncodingError::IoError(io) => Error::io(path, io),
        other => png_error(path, other.to_string()),
    }
}
