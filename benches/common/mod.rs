//! What several benches share: the pre-generated impacts they cycle through, so that nothing
//! is constant-folded and the benches measure the same inputs.

/// Impacts per input set.
pub const N: usize = 1024;

/// Speeds [m/s], angles [rad], spins about y [rad/s].
pub type Impacts = (Vec<f64>, Vec<f64>, Vec<f64>);

/// N impacts from a fixed LCG (seed 42): speed 0.5–25 m/s (beyond the tables' 20 m/s, so some
/// are clamped), angle 0–π/2, w_y ±1e5 rad/s.
pub fn impacts() -> Impacts {
    let mut s: u64 = 42;
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut v = Vec::new();
    let mut a = Vec::new();
    let mut w = Vec::new();
    for _ in 0..N {
        v.push(0.5 + 24.5 * next());
        a.push(std::f64::consts::FRAC_PI_2 * next());
        w.push(2e5 * (next() - 0.5));
    }
    (v, a, w)
}
