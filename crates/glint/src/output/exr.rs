//! OpenEXR: 32-bit float channels, values kept exactly, through the `exr`
//! crate. One layer, 64x64 tiles in increasing order, run-length compressed.
//! The tiles are compressed in parallel but written in order, so the same
//! pixels give the same bytes on every run (the crate's `FAST_LOSSLESS`
//! alone leaves the order unspecified: whichever tile finished first).

use std::io::{Seek, Write};

use ::exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes, LineOrder, WritableImage,
};

use super::{EncodeResult, Pixels};

/// Write `pixels` with one `f32` channel per entry of `pixels.names`.
pub(super) fn write(out: &mut (impl Write + Seek), pixels: &Pixels) -> EncodeResult {
    let channel_count = pixels.channels();
    let channels = pixels
        .names
        .iter()
        .enumerate()
        .map(|(index, &name)| {
            let samples: Vec<f32> = pixels.data.iter().skip(index).step_by(channel_count).copied().collect();
            AnyChannel::new(name, FlatSamples::F32(samples))
        })
        .collect();
    let layer = Layer::new(
        (pixels.width, pixels.height),
        LayerAttributes::default(),
        Encoding { line_order: LineOrder::Increasing, ..Encoding::FAST_LOSSLESS },
        AnyChannels::sort(channels),
    );
    Image::from_layer(layer).write().to_buffered(out).map_err(|err| err.to_string())
}
