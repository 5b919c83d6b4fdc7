//! Welding corners with identical coordinates into shared vertices (STL stores every corner anew).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Shared vertices in order of first use, and a vertex index per corner.
pub(crate) fn weld(corners: &[[f32; 3]]) -> (Vec<[f32; 3]>, Vec<u32>) {
    let mut map: HashMap<u128, u32, BuildHasherDefault<CornerHasher>> =
        HashMap::with_capacity_and_hasher(corners.len() / 4, BuildHasherDefault::default());
    let mut positions = Vec::with_capacity(corners.len() / 4);
    let mut indices = Vec::with_capacity(corners.len());
    for c in corners {
        // +0.0 and -0.0 are the same point.
        let [x, y, z] = c.map(|x| if x == 0.0 { 0u128 } else { u128::from(x.to_bits()) });
        let key = (x << 64) | (y << 32) | z;
        let next = positions.len() as u32;
        let index = *map.entry(key).or_insert_with(|| {
            positions.push(*c);
            next
        });
        indices.push(index);
    }
    (positions, indices)
}

/// A fast hash for three coordinate bit patterns; adversarial inputs can only slow it, not break it.
#[derive(Default)]
struct CornerHasher(u64);

impl Hasher for CornerHasher {
    fn finish(&self) -> u64 {
        // splitmix64's finaliser, so that low bits (which pick the bucket) depend on every input bit.
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.write_u64(u64::from(*b));
        }
    }

    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(26) ^ x).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }

    fn write_u128(&mut self, x: u128) {
        self.write_u64((x >> 64) as u64);
        self.write_u64(x as u64);
    }
}
