//! Tracker vectors → the impact frame of docs/design.md §2.
//!
//! The wall is z = 0 with its normal +z into the fluid; the carrier arrives with
//! v = V (cos θ, 0, −sin θ); y = z × x. Spins: `w_y` about +y, `w_par` about v̂,
//! `w_per` about y × v̂. Every CFD integrator needs exactly this, so the library does it once.
//!
//! All arithmetic is guarded: vectors are rescaled by their largest component before squaring,
//! so no input this function accepts can overflow or divide by zero.

use crate::model::{MAX_SPEED_M_S, MAX_SPIN_RAD_S};

/// A wall impact in the docs/design.md §2 frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImpactFrame {
    /// |v| [m/s].
    pub speed_m_s: f64,
    /// Impact angle from the wall plane [rad], in [0, π/2]; 0 for a particle moving away from
    /// (or parallel to) the wall.
    pub angle_rad: f64,
    /// Spin about +y = n̂ × x̂, the normal of the impact plane [rad/s].
    pub spin_y_rad_s: f64,
    /// Spin about the unit impact velocity v̂ [rad/s].
    pub spin_par_rad_s: f64,
    /// Spin about y × v̂ (in the impact plane, perpendicular to v̂) [rad/s].
    pub spin_per_rad_s: f64,
    /// The frame's unit vectors in world coordinates: x̂ (wall-parallel direction of
    /// motion), ŷ = ẑ × x̂, ẑ (the wall normal into the fluid).
    pub x_axis: [f64; 3],
    pub y_axis: [f64; 3],
    pub z_axis: [f64; 3],
}

impl ImpactFrame {
    /// A vector given in this frame, in world coordinates.
    pub fn to_world(&self, local: &[f64; 3]) -> [f64; 3] {
        std::array::from_fn(|i| self.x_axis[i] * local[0] + self.y_axis[i] * local[1] + self.z_axis[i] * local[2])
    }

    /// The carrier after the impact in world coordinates: velocity [m/s] from the velocity
    /// ratio v'/V, angular velocity [rad/s] from the frame spin ω'. A table answers for an
    /// incoming spin (0, w_y, 0); the parts of the real incoming spin it was not given
    /// (w_par about v̂, w_per about ŷ × v̂) are passed through unchanged rather than lost.
    pub fn rebound_to_world(&self, velocity_over_speed: &[f64; 3], spin_rad_s: &[f64; 3]) -> ([f64; 3], [f64; 3]) {
        (self.to_world(&velocity_over_speed.map(|u| u * self.speed_m_s)), self.spin_to_world(spin_rad_s))
    }

    /// A spin after the impact given in this frame (a table's, for an incoming (0, w_y, 0)),
    /// in world coordinates, with this impact's w_par and w_per added back unchanged.
    pub fn spin_to_world(&self, spin_rad_s: &[f64; 3]) -> [f64; 3] {
        let (s, c) = self.angle_rad.sin_cos();
        let (wp, wq) = (self.spin_par_rad_s, self.spin_per_rad_s);
        // v̂ = (cos θ, 0, −sin θ), ŷ × v̂ = (−sin θ, 0, −cos θ) in the frame.
        self.to_world(&[spin_rad_s[0] + wp * c - wq * s, spin_rad_s[1], spin_rad_s[2] - wp * s - wq * c])
    }
}

/// Why tracker vectors were refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    #[error("{0} has a NaN or infinite component")]
    NotFinite(&'static str),
    #[error("wall normal is the zero vector")]
    ZeroNormal,
    #[error("velocity component exceeds the physical bound of 1e6 m/s")]
    SpeedTooHigh,
    #[error("angular velocity component exceeds the bound of 1e12 rad/s")]
    SpinTooHigh,
}

type V3 = [f64; 3];

fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn scale(a: &V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn max_abs(a: &V3) -> f64 {
    a[0].abs().max(a[1].abs()).max(a[2].abs())
}

/// Unit vector and length of `a`, or None for the zero vector. Rescaling by the largest
/// component first keeps subnormal and huge inputs free of underflow-to-zero and overflow.
fn unit(a: &V3) -> Option<(V3, f64)> {
    let m = max_abs(a);
    if m == 0.0 {
        return None;
    }
    // Divide (not multiply by 1/m): 1/m overflows for a subnormal m, a_i / m never does.
    let b = [a[0] / m, a[1] / m, a[2] / m];
    let n = dot(&b, &b).sqrt(); // in [1, √3]
    Some((scale(&b, 1.0 / n), n * m))
}

fn finite(a: &V3, name: &'static str) -> Result<(), FrameError> {
    if a.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(FrameError::NotFinite(name))
    }
}

/// Any unit vector perpendicular to unit `n` (deterministic).
fn perpendicular(n: &V3) -> V3 {
    // Cross with the axis least aligned with n: never near-parallel.
    let axis = if n[0].abs() <= n[1].abs() && n[0].abs() <= n[2].abs() {
        [1.0, 0.0, 0.0]
    } else if n[1].abs() <= n[2].abs() {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    unit(&cross(n, &axis)).map(|(u, _)| u).unwrap_or([1.0, 0.0, 0.0])
}

/// Impact frame from a particle's velocity [m/s], angular velocity [rad/s] and the wall normal
/// (any non-zero length, pointing from the wall into the fluid — the opposite of OpenFOAM's
/// outward patch normal).
///
/// x̂ is the direction of the velocity's wall-parallel part. For a head-on impact that
/// direction is undefined; x̂ is then chosen so that the wall-parallel spin lies along +y
/// (w_y ≥ 0, w_per = 0), or arbitrary when there is no such spin either.
/// A particle moving away from or parallel to the wall gets angle 0 (no normal impact).
pub fn impact_frame(
    velocity_m_s: &V3,
    angular_velocity_rad_s: &V3,
    wall_normal: &V3,
) -> Result<ImpactFrame, FrameError> {
    finite(velocity_m_s, "velocity")?;
    finite(angular_velocity_rad_s, "angular velocity")?;
    finite(wall_normal, "wall normal")?;
    if max_abs(velocity_m_s) > MAX_SPEED_M_S {
        return Err(FrameError::SpeedTooHigh);
    }
    if max_abs(angular_velocity_rad_s) > MAX_SPIN_RAD_S {
        return Err(FrameError::SpinTooHigh);
    }
    let (n, _) = unit(wall_normal).ok_or(FrameError::ZeroNormal)?;
    let w = angular_velocity_rad_s;

    let vn = dot(velocity_m_s, &n);
    let vt = sub(velocity_m_s, &scale(&n, vn));
    let vt_len;
    let x = match unit(&vt) {
        Some((u, len)) => {
            vt_len = len;
            u
        }
        None => {
            vt_len = 0.0;
            let wt = sub(w, &scale(&n, dot(w, &n)));
            // y = n × x along w_t  ⇔  x = w_t × n (unit).
            match unit(&wt) {
                Some((u, _)) => cross(&u, &n),
                None => perpendicular(&n),
            }
        }
    };
    let y = cross(&n, &x);
    let speed = unit(velocity_m_s).map(|(_, l)| l).unwrap_or(0.0);
    // θ from the wall plane; atan2 is exact at both ends and never divides.
    let angle = if vn < 0.0 { (-vn).atan2(vt_len) } else { 0.0 };
    let (s, c) = angle.sin_cos();
    // v̂ = cos θ x̂ − sin θ n̂;  y × v̂ = −sin θ x̂ − cos θ n̂ (docs/design.md §2 frame).
    let v_hat = sub(&scale(&x, c), &scale(&n, s));
    let per = sub(&scale(&x, -s), &scale(&n, c));
    Ok(ImpactFrame {
        speed_m_s: speed,
        angle_rad: angle,
        spin_y_rad_s: dot(w, &y),
        spin_par_rad_s: dot(w, &v_hat),
        spin_per_rad_s: dot(w, &per),
        x_axis: x,
        y_axis: y,
        z_axis: n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    #[test]
    fn head_on_and_grazing() {
        let f = impact_frame(&[0.0, 0.0, -10.0], &[0.0; 3], &[0.0, 0.0, 1.0]).unwrap();
        assert!(close(f.speed_m_s, 10.0) && close(f.angle_rad, FRAC_PI_2));
        let f = impact_frame(&[3.0, 0.0, 0.0], &[0.0; 3], &[0.0, 0.0, 2.0]).unwrap();
        assert!(close(f.speed_m_s, 3.0) && f.angle_rad == 0.0);
        let f = impact_frame(&[1.0, 0.0, -1.0], &[0.0; 3], &[0.0, 0.0, 1.0]).unwrap();
        assert!(close(f.angle_rad, FRAC_PI_4));
    }

    #[test]
    fn moving_away_is_angle_zero() {
        let f = impact_frame(&[1.0, 0.0, 1.0], &[0.0; 3], &[0.0, 0.0, 1.0]).unwrap();
        assert_eq!(f.angle_rad, 0.0);
        assert!(close(f.speed_m_s, 2f64.sqrt()));
    }

    #[test]
    fn spin_axes_and_signs() {
        // v along +x/-z, 45°: y = z × x = +y.
        let v = [1.0, 0.0, -1.0];
        let n = [0.0, 0.0, 1.0];
        for sgn in [1.0, -1.0] {
            let f = impact_frame(&v, &[0.0, 5.0 * sgn, 0.0], &n).unwrap();
            assert!(
                close(f.spin_y_rad_s, 5.0 * sgn) && f.spin_par_rad_s.abs() < 1e-12 && f.spin_per_rad_s.abs() < 1e-12
            );
            // spin about v̂ itself
            let vh = [sgn * 2f64.sqrt() / 2.0, 0.0, -sgn * 2f64.sqrt() / 2.0];
            let f = impact_frame(&v, &vh, &n).unwrap();
            assert!(close(f.spin_par_rad_s, sgn) && f.spin_y_rad_s.abs() < 1e-12 && f.spin_per_rad_s.abs() < 1e-12);
            // about y × v̂ = (−sinθ, 0, −cosθ)
            let per = [-sgn * 2f64.sqrt() / 2.0, 0.0, -sgn * 2f64.sqrt() / 2.0];
            let f = impact_frame(&v, &per, &n).unwrap();
            assert!(close(f.spin_per_rad_s, sgn) && f.spin_y_rad_s.abs() < 1e-12 && f.spin_par_rad_s.abs() < 1e-12);
        }
    }

    #[test]
    fn positive_w_y_moves_contact_point_backwards() {
        // docs/design.md §2: with w_y > 0 the contact point (−R n̂) moves along −x̂.
        let v = [0.0, 3.0, -1.0]; // tangential motion along +y_world
        let n = [0.0, 0.0, 1.0];
        let w = [-7.0, 0.0, 0.0]; // world spin
        let f = impact_frame(&v, &w, &n).unwrap();
        let x = [0.0, 1.0, 0.0];
        let y = cross(&n, &x);
        let contact_vel = cross(&w, &[0.0, 0.0, -1.0]);
        assert!(close(f.spin_y_rad_s, dot(&w, &y)));
        assert!(f.spin_y_rad_s > 0.0 && dot(&contact_vel, &x) < 0.0);
    }

    #[test]
    fn tilted_wall_is_rotation_invariant() {
        // Rotate a known impact by 90° about x: wall normal becomes −y... check angle & w_y.
        let f0 = impact_frame(&[2.0, 0.0, -1.0], &[0.3, 4.0, -0.2], &[0.0, 0.0, 1.0]).unwrap();
        // rotation (x, y, z) → (x, −z, y)
        let r = |a: [f64; 3]| [a[0], -a[2], a[1]];
        let f1 = impact_frame(&r([2.0, 0.0, -1.0]), &r([0.3, 4.0, -0.2]), &r([0.0, 0.0, 1.0])).unwrap();
        assert!(close(f0.angle_rad, f1.angle_rad) && close(f0.spin_y_rad_s, f1.spin_y_rad_s));
        assert!(close(f0.spin_par_rad_s, f1.spin_par_rad_s) && close(f0.spin_per_rad_s, f1.spin_per_rad_s));
    }

    #[test]
    fn head_on_puts_tangential_spin_on_y() {
        let f = impact_frame(&[0.0, 0.0, -1.0], &[3.0, 4.0, 0.0], &[0.0, 0.0, 1.0]).unwrap();
        assert!(close(f.spin_y_rad_s, 5.0) && f.spin_per_rad_s.abs() < 1e-12);
    }

    #[test]
    fn frame_axes_map_back_to_the_world() {
        let (v, w, n) = ([2.0, -1.0, -3.0], [40.0, -7.0, 11.0], [0.2, 0.1, 2.0]);
        let f = impact_frame(&v, &w, &n).unwrap();
        // Orthonormal and right-handed.
        for (a, b) in [(&f.x_axis, &f.y_axis), (&f.y_axis, &f.z_axis), (&f.x_axis, &f.z_axis)] {
            assert!(dot(a, b).abs() < 1e-15);
        }
        let c = cross(&f.z_axis, &f.x_axis);
        assert!((0..3).all(|i| (c[i] - f.y_axis[i]).abs() < 1e-15));
        // The incoming velocity is V (cos θ, 0, −sin θ) in the frame.
        let (s, co) = f.angle_rad.sin_cos();
        let back = f.to_world(&[f.speed_m_s * co, 0.0, -f.speed_m_s * s]);
        assert!((0..3).all(|i| close(back[i], v[i])), "{back:?}");
        // A rebound that changes nothing gives the incoming vectors back, spin included
        // (w_par and w_per pass through).
        let (vw, ww) = f.rebound_to_world(&[co, 0.0, -s], &[0.0, f.spin_y_rad_s, 0.0]);
        assert!((0..3).all(|i| close(vw[i], v[i]) && close(ww[i], w[i])), "{vw:?} {ww:?}");
    }

    #[test]
    fn bad_vectors() {
        assert_eq!(impact_frame(&[1.0; 3], &[0.0; 3], &[0.0; 3]), Err(FrameError::ZeroNormal));
        assert!(matches!(
            impact_frame(&[f64::NAN, 0.0, 0.0], &[0.0; 3], &[0.0, 0.0, 1.0]),
            Err(FrameError::NotFinite(_))
        ));
        assert!(matches!(
            impact_frame(&[0.0; 3], &[0.0; 3], &[0.0, f64::INFINITY, 1.0]),
            Err(FrameError::NotFinite(_))
        ));
        assert_eq!(impact_frame(&[2e6, 0.0, 0.0], &[0.0; 3], &[0.0, 0.0, 1.0]), Err(FrameError::SpeedTooHigh));
        // subnormal normal still works
        let f = impact_frame(&[0.0, 0.0, -1.0], &[0.0; 3], &[0.0, 0.0, 5e-324]).unwrap();
        assert!(close(f.angle_rad, FRAC_PI_2));
    }
}
