//! [`Offscreen`]: the renderer without a window. It makes its own wgpu
//! instance, adapter (Vulkan; a software adapter such as Mesa's lavapipe
//! allowed) and device, renders into a texture and reads the RGBA8 pixels back.

use std::path::Path;

use treefire::world::World;

use crate::camera::Camera;
use crate::error::RenderError;
use crate::renderer::{check_size, Renderer};

/// Pixel format of the offscreen target (8-bit sRGB).
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// A headless renderer with its own device.
pub struct Offscreen {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The renderer (settings may be changed between frames).
    pub renderer: Renderer,
    target: wgpu::Texture,
    target_view: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
    width: u32,
    height: u32,
    pixels: Vec<u8>,
    adapter_name: String,
}

impl Offscreen {
    /// A `width` × `height` headless renderer. Errors with [`RenderError::NoAdapter`] when no GPU
    /// adapter (hardware or software) exists.
    pub fn new(width: u32, height: u32) -> Result<Offscreen, RenderError> {
        // Vulkan (lavapipe on a machine without a GPU) unless WGPU_BACKEND says otherwise:
        // `WGPU_BACKEND=gl` renders through GL (e.g. Mesa llvmpipe over EGL).
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc.with_env());
        let adapter = pollster::block_on(request_adapter(&instance)).ok_or(RenderError::NoAdapter)?;
        let info = adapter.get_info();
        let adapter_name = format!("{} ({:?})", info.name, info.backend);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("treefire offscreen"),
            required_features: wgpu::Features::empty(),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device { adapter: adapter_name.clone(), message: e.to_string() })?;
        check_size(&device, width, height)?;
        let renderer = Renderer::new(&device, &queue, FORMAT, width, height)?;
        let (target, target_view) = target(&device, width, height);
        let padded_row = (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Offscreen {
            device,
            queue,
            renderer,
            target,
            target_view,
            readback,
            padded_row,
            width,
            height,
            pixels: vec![0; 4 * width as usize * height as usize],
            adapter_name,
        })
    }

    /// The adapter in use, e.g. `llvmpipe (LLVM 19.1.7, 256 bits) (Vulkan)`.
    pub fn adapter_name(&self) -> &str {
        &self.adapter_name
    }

    /// Image size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Uploads `world` (advancing glow and sparks by `dt`), renders it from
    /// `camera` and returns the RGBA8 (sRGB) pixels, rows top to bottom.
    pub fn render_rgba(&mut self, world: &World, camera: &Camera, dt: f32) -> Result<Vec<u8>, RenderError> {
        self.renderer.update(&self.device, &self.queue, world, dt);
        self.renderer.render(&self.device, &self.queue, &self.target_view, camera);
        self.read_back()?;
        Ok(self.pixels.clone())
    }

    /// Uploads `world` and advances glow and sparks by `dt` without drawing
    /// (to keep the renderer's state in step with every simulation frame).
    pub fn renderer_update(&mut self, world: &World, dt: f32) {
        self.renderer.update(&self.device, &self.queue, world, dt);
    }

    /// The pixels of the last frame (RGBA8, rows top to bottom) without copying.
    pub fn pixels(&self) -> &[u8] {
        &self.pixels
    }

    /// Writes the last frame as a PNG, atomically (temp file + rename).
    pub fn save_png(&self, path: &Path) -> Result<(), RenderError> {
        let bytes = encode_png(&self.pixels, self.width, self.height)
            .map_err(|message| RenderError::Write { path: path.to_path_buf(), message })?;
        treefire::export::write_atomic(path, &bytes)
            .map_err(|e| RenderError::Write { path: path.to_path_buf(), message: e.to_string() })
    }

    fn read_back(&mut self) -> Result<(), RenderError> {
        let mut encoder =
            self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.target,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d { width: self.width, height: self.height, depth_or_array_layers: 1 },
        );
        self.queue.submit([encoder.finish()]);
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        {
            let data = slice.get_mapped_range().map_err(|e| RenderError::Readback(e.to_string()))?;
            let row = 4 * self.width as usize;
            for (y, out) in self.pixels.chunks_exact_mut(row).enumerate() {
                let start = y * self.padded_row as usize;
                out.copy_from_slice(&data[start..start + row]);
            }
        }
        self.readback.unmap();
        Ok(())
    }
}

/// A hardware adapter if there is one, else a software (fallback) adapter.
async fn request_adapter(instance: &wgpu::Instance) -> Option<wgpu::Adapter> {
    for fallback in [false, true] {
        let options = wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: fallback,
            compatible_surface: None,
            ..Default::default()
        };
        if let Ok(a) = instance.request_adapter(&options).await {
            return Some(a);
        }
    }
    None
}

fn target(device: &wgpu::Device, w: u32, h: u32) -> (wgpu::Texture, wgpu::TextureView) {
    let tex = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("offscreen target"),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = tex.create_view(&Default::default());
    (tex, view)
}

/// RGBA8 pixels → PNG bytes.
pub fn encode_png(rgba: &[u8], width: u32, height: u32) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut w = enc.write_header().map_err(|e| e.to_string())?;
        w.write_image_data(rgba).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// PNG bytes → (RGBA8 pixels, width, height); for the render test's reference image.
pub fn decode_png(bytes: &[u8]) -> Result<(Vec<u8>, u32, u32), String> {
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::normalize_to_color8() | png::Transformations::ALPHA);
    let mut reader = dec.read_info().map_err(|e| e.to_string())?;
    let mut buf = vec![0; reader.output_buffer_size().ok_or("PNG too large")?];
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    buf.truncate(info.buffer_size());
    if info.color_type != png::ColorType::Rgba {
        return Err(format!("expected RGBA after transformations, got {:?}", info.color_type));
    }
    Ok((buf, info.width, info.height))
}
