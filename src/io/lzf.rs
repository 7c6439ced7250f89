//! LZF decompression (Marc Lehmann's liblzf format), as used by PCD `binary_compressed`.
//!
//! The format is a sequence of runs, each opened by a control byte `c`:
//! * `c < 32`: a literal run of `c + 1` bytes copied from the input;
//! * otherwise a back reference: length `(c >> 5) + 2` (when `c >> 5 == 7` one more byte
//!   is added to the length), distance `((c & 31) << 8) + next byte + 1` back from the
//!   current end of the output; the copy may overlap what it writes.
//!
//! The output never grows past `out_len`, so the memory used is bounded by the caller's
//! (already validated) expected size, and at most 88 times the input (264 output bytes from 3
//! input bytes is the largest run).

/// Why a stream could not be decompressed; offsets are into the compressed input.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum LzfError {
    /// The input ends inside a run.
    InputEnds { at: usize },
    /// A run would write past the expected output size.
    TooLong { at: usize },
    /// A back reference points before the start of the output.
    BadReference { at: usize },
    /// The input ended before the expected output size was reached.
    TooShort { got: usize },
}

/// The largest output a valid stream can produce per input byte (rounded up).
pub(crate) const MAX_RATIO: usize = 88;

/// Decompresses `input`, which must yield exactly `out_len` bytes.
pub(crate) fn decompress(input: &[u8], out_len: usize) -> Result<Vec<u8>, LzfError> {
    let mut out: Vec<u8> = Vec::with_capacity(out_len.min(input.len().saturating_mul(MAX_RATIO)));
    let mut ip = 0usize;
    while ip < input.len() {
        let at = ip;
        let ctrl = input[ip] as usize;
        ip += 1;
        if ctrl < 32 {
            let len = ctrl + 1;
            let lit = input.get(ip..ip + len).ok_or(LzfError::InputEnds { at })?;
            if out.len() + len > out_len {
                return Err(LzfError::TooLong { at });
            }
            out.extend_from_slice(lit);
            ip += len;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += *input.get(ip).ok_or(LzfError::InputEnds { at })? as usize;
                ip += 1;
            }
            let low = *input.get(ip).ok_or(LzfError::InputEnds { at })? as usize;
            ip += 1;
            let len = len + 2;
            let dist = ((ctrl & 0x1f) << 8) + low + 1;
            if dist > out.len() {
                return Err(LzfError::BadReference { at });
            }
            if out.len() + len > out_len {
                return Err(LzfError::TooLong { at });
            }
            let start = out.len() - dist;
            if dist >= len {
                out.extend_from_within(start..start + len);
            } else {
                for k in 0..len {
                    let b = out[start + k];
                    out.push(b);
                }
            }
        }
    }
    if out.len() != out_len {
        return Err(LzfError::TooShort { got: out.len() });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literal_and_overlapping_reference() {
        // "ab" literal, then a back reference of length 4 at distance 2: "ababab".
        let input = [1, b'a', b'b', (2 << 5), 1];
        assert_eq!(decompress(&input, 6).unwrap(), b"ababab");
    }

    #[test]
    fn long_reference_uses_extra_length_byte() {
        let input = [0, b'z', (7 << 5), 1, 0];
        assert_eq!(decompress(&input, 11).unwrap(), vec![b'z'; 11]);
    }

    #[test]
    fn errors() {
        assert_eq!(decompress(&[3, 1], 4), Err(LzfError::InputEnds { at: 0 }));
        assert_eq!(
            decompress(&[0, 1, 32, 5], 9),
            Err(LzfError::BadReference { at: 2 })
        );
        assert_eq!(decompress(&[1, 1, 2], 1), Err(LzfError::TooLong { at: 0 }));
        assert_eq!(decompress(&[0, 1], 2), Err(LzfError::TooShort { got: 1 }));
    }
}
