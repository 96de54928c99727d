//! Small geometric kernels on reference positions.

use nalgebra::Vector3;

/// Closest points of segments [p1,q1] and [p2,q2]: returns (distance, point on 1, point on 2).
/// Degenerate (zero-length) segments are handled as points (Ericson, Real-Time Collision
/// Detection, §5.1.9).
pub fn segment_distance(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> (f64, Vector3<f64>, Vector3<f64>) {
    const EPS: f64 = 1e-300;
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    let (s, t);
    if a <= EPS && e <= EPS {
        s = 0.0;
        t = 0.0;
    } else if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > 1e-14 * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    let c1 = p1 + d1 * s;
    let c2 = p2 + d2 * t;
    ((c1 - c2).norm(), c1, c2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn crossing_segments_apart_in_z() {
        let (d, c1, c2) = segment_distance(
            &Vector3::new(-1.0, 0.0, 0.0),
            &Vector3::new(1.0, 0.0, 0.0),
            &Vector3::new(0.0, -1.0, 0.7),
            &Vector3::new(0.0, 1.0, 0.7),
        );
        assert_relative_eq!(d, 0.7, epsilon = 1e-14);
        assert_relative_eq!(c1, Vector3::zeros(), epsilon = 1e-14);
        assert_relative_eq!(c2, Vector3::new(0.0, 0.0, 0.7), epsilon = 1e-14);
    }

    #[test]
    fn parallel_and_point_segments() {
        let (d, _, _) = segment_distance(
            &Vector3::new(0.0, 0.0, 0.0),
            &Vector3::new(1.0, 0.0, 0.0),
            &Vector3::new(0.5, 2.0, 0.0),
            &Vector3::new(3.0, 2.0, 0.0),
        );
        assert_relative_eq!(d, 2.0, epsilon = 1e-14);
        let p = Vector3::new(3.0, 4.0, 0.0);
        let (d, _, _) = segment_distance(&p, &p, &Vector3::zeros(), &Vector3::zeros());
        assert_relative_eq!(d, 5.0, epsilon = 1e-14);
        // end point of one segment closest to the interior of the other
        let (d, _, _) = segment_distance(
            &Vector3::new(0.0, 0.0, 0.0),
            &Vector3::new(1.0, 0.0, 0.0),
            &Vector3::new(2.0, -1.0, 0.0),
            &Vector3::new(2.0, 1.0, 0.0),
        );
        assert_relative_eq!(d, 1.0, epsilon = 1e-14);
    }
}
