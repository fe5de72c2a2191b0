//! Seeding: one generator per task, derived from a base seed and the task's index, so that
//! parallel work gives the same numbers whatever the thread count.

use rand::SeedableRng;

/// The generator parasym uses everywhere: xoshiro256++, whose output stream is fixed by its
/// published definition (unlike `StdRng`, which may change between rand releases).
pub type SeedRng = rand::rngs::Xoshiro256PlusPlus;

/// splitmix64's finaliser: a bijective mix of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of task `index` under `base`: distinct tasks get unrelated streams.
pub fn task_seed(base: u64, index: u64) -> u64 {
    mix(mix(base ^ 0x5851_f42d_4c95_7f2d)
        .wrapping_add(mix(index.wrapping_add(0x9e37_79b9_7f4a_7c15))))
}

/// A generator seeded with `seed`.
pub fn rng(seed: u64) -> SeedRng {
    SeedRng::seed_from_u64(seed)
}

/// The generator of task `index` under `base` (see [`task_seed`]).
pub fn task_rng(base: u64, index: u64) -> SeedRng {
    rng(task_seed(base, index))
}
