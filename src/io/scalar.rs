//! Binary scalar types shared by the PLY and PCD readers.

/// A fixed-size numeric type as stored in a binary file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Scalar {
    /// Size in bytes.
    pub(crate) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    /// True for the integer types.
    pub(crate) fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// Decodes `bytes` (exactly [`Scalar::size`] long) as a number, widened to f64.
    pub(crate) fn decode(self, bytes: &[u8], big_endian: bool) -> f64 {
        let mut buf = [0u8; 8];
        let n = self.size();
        buf[..n].copy_from_slice(&bytes[..n]);
        if big_endian {
            buf[..n].reverse();
        }
        let le8 = buf;
        match self {
            Scalar::I8 => le8[0] as i8 as f64,
            Scalar::U8 => le8[0] as f64,
            Scalar::I16 => i16::from_le_bytes([le8[0], le8[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([le8[0], le8[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes(first4(&le8)) as f64,
            Scalar::U32 => u32::from_le_bytes(first4(&le8)) as f64,
            Scalar::F32 => f32::from_le_bytes(first4(&le8)) as f64,
            Scalar::I64 => i64::from_le_bytes(le8) as f64,
            Scalar::U64 => u64::from_le_bytes(le8) as f64,
            Scalar::F64 => f64::from_le_bytes(le8),
        }
    }

    /// Decodes an integer count (list lengths); `None` when negative or not an integer type.
    pub(crate) fn decode_count(self, bytes: &[u8], big_endian: bool) -> Option<u64> {
        if !self.is_integer() {
            return None;
        }
        let v = self.decode(bytes, big_endian);
        if v < 0.0 {
            None
        } else {
            Some(v as u64)
        }
    }
}

fn first4(b: &[u8; 8]) -> [u8; 4] {
    [b[0], b[1], b[2], b[3]]
}

/// A read position over an in-memory file, so every error can name its byte offset.
pub(crate) struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    /// A cursor at `pos` in `data`.
    pub(crate) fn new(data: &'a [u8], pos: usize) -> Self {
        Self {
            data,
            pos: pos.min(data.len()),
        }
    }

    /// The current offset from the start of the file.
    pub(crate) fn pos(&self) -> usize {
        self.pos
    }

    /// Bytes left.
    pub(crate) fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    /// The unread bytes.
    pub(crate) fn rest(&self) -> &'a [u8] {
        &self.data[self.pos..]
    }

    /// Takes the next `n` bytes, or `None` (consuming nothing) when fewer remain.
    pub(crate) fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        if n > self.remaining() {
            return None;
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Some(s)
    }
}
