//! Saving the window's pixels as a PNG, atomically (temp file + rename).

use std::path::Path;

use anyhow::{Context, Result};
use eframe::egui::ColorImage;
use treefire::export::write_atomic;

/// RGBA8 PNG bytes of `image`.
pub fn encode_png(image: &ColorImage) -> Result<Vec<u8>> {
    let [w, h] = image.size;
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().context("PNG header")?;
        writer.write_image_data(image.as_raw()).context("PNG data")?;
    }
    Ok(out)
}

/// Writes `image` to `path` as a PNG.
pub fn save_png(path: &Path, image: &ColorImage) -> Result<()> {
    let bytes = encode_png(image)?;
    // write_atomic's error names the file and the cause.
    write_atomic(path, &bytes).context("cannot write the screenshot")?;
    Ok(())
}
