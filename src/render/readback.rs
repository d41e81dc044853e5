//! Copying a rendered texture back to the CPU. wgpu requires each row of a
//! texture-to-buffer copy to start at a multiple of 256 bytes; [`RowLayout`]
//! owns that arithmetic and strips the padding, once.

/// The row layout of a texture copied into a buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowLayout {
    pub width: u32,
    pub height: u32,
    pub bytes_per_pixel: u32,
}

impl RowLayout {
    pub fn new(width: u32, height: u32, bytes_per_pixel: u32) -> RowLayout {
        RowLayout {
            width,
            height,
            bytes_per_pixel,
        }
    }

    /// Bytes of pixel data in one row.
    pub fn unpadded_bytes_per_row(&self) -> u32 {
        self.width * self.bytes_per_pixel
    }

    /// Bytes one row occupies in the buffer (a multiple of 256).
    pub fn padded_bytes_per_row(&self) -> u32 {
        self.unpadded_bytes_per_row()
            .div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
    }

    /// Size of the buffer that receives the copy.
    pub fn buffer_size(&self) -> u64 {
        self.padded_bytes_per_row() as u64 * self.height as u64
    }

    /// The pixel rows of a padded buffer, padding removed.
    pub fn strip_padding(&self, padded: &[u8]) -> Vec<u8> {
        let (padded_row, row) = (
            self.padded_bytes_per_row() as usize,
            self.unpadded_bytes_per_row() as usize,
        );
        let mut pixels = Vec::with_capacity(row * self.height as usize);
        for line in padded.chunks(padded_row).take(self.height as usize) {
            pixels.extend_from_slice(&line[..row]);
        }
        pixels
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_padded_to_256_bytes_and_stripped_once() {
        let layout = RowLayout::new(3, 2, 4);
        assert_eq!(layout.unpadded_bytes_per_row(), 12);
        assert_eq!(layout.padded_bytes_per_row(), 256);
        assert_eq!(layout.buffer_size(), 512);
        let mut padded = vec![0u8; 512];
        padded[..12].copy_from_slice(&[1; 12]);
        padded[256..268].copy_from_slice(&[2; 12]);
        let pixels = layout.strip_padding(&padded);
        assert_eq!(pixels, [[1u8; 12], [2u8; 12]].concat());
        // 640 × 4 bytes is already aligned.
        assert_eq!(RowLayout::new(640, 480, 4).padded_bytes_per_row(), 2560);
    }
}
