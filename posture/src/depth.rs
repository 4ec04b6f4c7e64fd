//! A 16-bit depth image.

use crate::Error;

/// One depth frame: `width * height` raw 16-bit depth units, row-major;
/// 0 means "no reading". Multiply by the intrinsics' `depth_scale` for metres.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DepthImage {
    width: u32,
    height: u32,
    data: Vec<u16>,
}

impl DepthImage {
    /// Wraps raw depth units; the length must be `width * height`.
    pub fn new(width: u32, height: u32, data: Vec<u16>) -> Result<Self, Error> {
        // checked: on a 32-bit target two u32 sides can overflow usize
        let expected = (width as usize).checked_mul(height as usize);
        if width == 0 || height == 0 || expected != Some(data.len()) {
            return Err(Error::ImageSize {
                expected_width: width,
                expected_height: height,
                got: data.len(),
            });
        }
        Ok(DepthImage {
            width,
            height,
            data,
        })
    }

    /// An image of zeros (no readings).
    #[must_use]
    pub fn empty(width: u32, height: u32) -> Self {
        DepthImage {
            width,
            height,
            data: vec![0; width as usize * height as usize],
        }
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The raw depth units, row-major.
    #[must_use]
    pub fn data(&self) -> &[u16] {
        &self.data
    }

    /// The raw depth units, mutable.
    pub fn data_mut(&mut self) -> &mut [u16] {
        &mut self.data
    }

    /// The raw value at `(u, v)`, `None` outside the image.
    #[must_use]
    pub fn get(&self, u: u32, v: u32) -> Option<u16> {
        (u < self.width && v < self.height)
            .then(|| self.data[v as usize * self.width as usize + u as usize])
    }

    /// Consumes the image and returns its raw data.
    #[must_use]
    pub fn into_data(self) -> Vec<u16> {
        self.data
    }
}
