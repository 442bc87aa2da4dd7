//! The per-sample random streams.
//!
//! Sample `i` of a sweep with seed `s` draws from ChaCha20 (`rand_chacha::ChaCha20Rng`, the
//! 20-round cipher of D. J. Bernstein with a 64-bit block counter and a 64-bit stream id)
//! keyed by `s` (little-endian in the first 8 of the 32 key bytes, the rest zero) on
//! stream `i`. The stream depends on nothing else: not on the thread that runs the sample,
//! the chunk it belongs to or the machine, so a sweep gives the same bits on 1 or N
//! threads, in any chunking, under any executor. `rand_chacha` documents its output as
//! reproducible (value-stable) across versions and platforms; the test
//! `chacha20_matches_rfc_8439` pins it to the cipher's published keystream.
//!
//! Layout of one sample's stream, one 64-bit word per use so that changing one
//! distribution never shifts another parameter's draw:
//! word 0 → the seed of the simulation's own noise (measurement noise), words 1, 2, …
//! → the perturbations in the order the sweep lists them.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha20Rng;

/// The random stream of one sample.
pub struct SampleStream {
    rng: ChaCha20Rng,
}

impl SampleStream {
    /// The stream of sample `index` in a sweep seeded with `seed`.
    pub fn new(seed: u64, index: u64) -> Self {
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        let mut rng = ChaCha20Rng::from_seed(key);
        rng.set_stream(index);
        SampleStream { rng }
    }

    /// The next 64-bit word.
    pub fn next_u64(&mut self) -> u64 {
        self.rng.next_u64()
    }

    /// A uniform number in the open interval (0, 1): the top 52 bits of the next word,
    /// offset by half a unit so that neither 0 nor 1 occurs (inverse CDFs stay finite).
    pub fn next_open01(&mut self) -> f64 {
        open01(self.next_u64())
    }
}

/// Map a 64-bit word to (0, 1): `((w >> 12) + 0.5) · 2⁻⁵²`, exact in f64 (the sum has
/// at most 53 significant bits), so the result lies in [2⁻⁵³, 1 − 2⁻⁵³].
pub fn open01(word: u64) -> f64 {
    ((word >> 12) as f64 + 0.5) * (1.0 / 4_503_599_627_370_496.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 8439 appendix A.1, test vector 1: the ChaCha20 block of the all-zero key,
    /// nonce and counter. `rand_chacha` with a zero key on stream 0 is that cipher, so its
    /// first words are this keystream read little-endian.
    #[test]
    fn chacha20_matches_rfc_8439() {
        let expected: [u8; 16] = [
            0x76, 0xb8, 0xe0, 0xad, 0xa0, 0xf1, 0x3d, 0x90, 0x40, 0x5d, 0x6a, 0xe5, 0x53, 0x86,
            0xbd, 0x28,
        ];
        let mut s = SampleStream::new(0, 0);
        let w0 = s.next_u64().to_le_bytes();
        let w1 = s.next_u64().to_le_bytes();
        assert_eq!(&w0[..], &expected[..8]);
        assert_eq!(&w1[..], &expected[8..]);
    }

    #[test]
    fn open01_is_open() {
        assert!(open01(0) > 0.0);
        assert!(open01(u64::MAX) < 1.0);
        assert_eq!(open01(0), 0.5 / 4_503_599_627_370_496.0);
        assert_eq!(open01(u64::MAX), 1.0 - 0.5 / 4_503_599_627_370_496.0);
    }

    #[test]
    fn streams_differ_by_index_and_seed() {
        let a = SampleStream::new(7, 0).next_u64();
        let b = SampleStream::new(7, 1).next_u64();
        let c = SampleStream::new(8, 0).next_u64();
        assert_ne!(a, b);
        assert_ne!(a, c);
        assert_eq!(a, SampleStream::new(7, 0).next_u64());
    }
}
