//! A 64-bit hash of the particle state, in stable-id order, so two runs can be compared bitwise.

use crate::particles::Particles;

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a over the bits of position, velocity and angular velocity of every particle,
/// visited in stable-id order (independent of storage order).
pub fn state_hash(p: &Particles) -> u64 {
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_unstable_by_key(|&i| p.id[i]);
    let mut h = FNV_OFFSET;
    let mut feed = |bits: u64| h = fnv1a_extend(h, &bits.to_le_bytes());
    for i in order {
        feed(p.id[i] as u64);
        for v in [p.pos[i], p.vel[i], p.omega[i]] {
            feed(v.x.to_bits());
            feed(v.y.to_bits());
            feed(v.z.to_bits());
        }
    }
    h
}

/// FNV-1a of `bytes` (the checkpoint's checksum and scene fingerprint): any one changed byte
/// changes it.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    fnv1a_extend(FNV_OFFSET, bytes)
}

fn fnv1a_extend(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(FNV_PRIME);
    }
    h
}

/// `h` continued over more bits (a gas phase's fields after the particles').
pub fn extend(h: u64, bits: impl IntoIterator<Item = u64>) -> u64 {
    bits.into_iter().fold(h, |h, b| fnv1a_extend(h, &b.to_le_bytes()))
}

/// The hash as the 16-digit hex string written to summaries.
pub fn state_hash_hex(p: &Particles) -> String {
    format!("{:016x}", state_hash(p))
}
