//! A picture as plain pixels ([`Image`]), the window of the x–z plane it shows ([`View`]),
//! and its PNG encoding (written atomically). Shared by the renderer and its overlays.

use std::path::Path;

use crate::error::{ErrorKind, Result, UnjamError};

/// The window of the x–z plane drawn, and the image width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Lower-left corner (x, z), m.
    pub lo: (f64, f64),
    /// Upper-right corner (x, z), m.
    pub hi: (f64, f64),
    /// Image width, pixels (the height follows the window's aspect).
    pub width: u32,
}

/// Background colour (white).
pub const BACKGROUND: [u8; 3] = [255, 255, 255];

/// An RGB image.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Rows top to bottom, RGB.
    pub rgb: Vec<u8>,
}

impl Image {
    /// The colour at pixel (x, y) from the top-left.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let k = 3 * (y as usize * self.width as usize + x as usize);
        [self.rgb[k], self.rgb[k + 1], self.rgb[k + 2]]
    }

    /// Writes a PNG.
    pub fn save_png(&self, path: &Path) -> Result<()> {
        let fail = |e: &dyn std::fmt::Display| {
            UnjamError::new(ErrorKind::Io, format!("{}: {e}", path.display()))
        };
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::Best);
            enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
            let mut w = enc.write_header().map_err(|e| fail(&e))?;
            w.write_image_data(&self.rgb).map_err(|e| fail(&e))?;
        }
        crate::io::atomic::write_atomic(path, &bytes)
    }
}
