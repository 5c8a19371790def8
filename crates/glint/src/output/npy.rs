//! NumPy's `.npy` array file, format version 1.0, written directly.
//!
//! The layout (NumPy's `numpy.lib.format`): the magic `\x93NUMPY`, the
//! version bytes `1 0`, a little-endian `u16` header length, then an ASCII
//! Python dict literal padded with spaces and ended by `\n` so that the data
//! starts at a multiple of 64 bytes, then the raw little-endian `float32`
//! values in C (row-major) order.

use std::io::Write;

use super::{EncodeResult, Pixels};

/// NumPy aligns the start of the data to this many bytes.
const ALIGNMENT: usize = 64;

/// The magic, version, length and padded dict for a C-ordered `<f4` array of
/// shape `shape` (two or more dimensions).
pub(super) fn header(shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    let dict = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({}), }}", dims.join(", "));
    // 6 magic + 2 version + 2 length bytes, the dict, at least one space or
    // the newline: round the whole up to the alignment.
    let unpadded = 10 + dict.len() + 1;
    let total = unpadded.div_ceil(ALIGNMENT) * ALIGNMENT;
    let header_len = total - 10;
    let mut bytes = Vec::with_capacity(total);
    bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
    // The dict of a 2-D or 3-D shape is well under 65535 bytes, version 1.0's limit.
    bytes.extend_from_slice(&(header_len as u16).to_le_bytes());
    bytes.extend_from_slice(dict.as_bytes());
    bytes.resize(total - 1, b' ');
    bytes.push(b'\n');
    bytes
}

/// Write `pixels` as an array of shape `(height, width, channels)`.
pub(super) fn write(out: &mut impl Write, pixels: &Pixels) -> EncodeResult {
    out.write_all(&header(&[pixels.height, pixels.width, pixels.channels()])).map_err(|err| err.to_string())?;
    let mut bytes = Vec::with_capacity(4 * pixels.data.len());
    for value in pixels.data {
        bytes.extend_from_slice(&value.to_le_bytes());
    }
    out.write_all(&bytes).map_err(|err| err.to_string())
}

/// Write `data` as a table of shape `(rows, columns)`.
pub(super) fn write_table(out: &mut impl Write, rows: usize, columns: usize, data: &[f32]) -> EncodeResult {
    out.write_all(&header(&[rows, columns])).map_err(|err| err.to_string())?;
    let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    out.write_all(&bytes).map_err(|err| err.to_string())
}
