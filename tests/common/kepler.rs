//! Vectors as arrays and an exact Kepler step, written for the tests (not the engine's),
//! shared by the tether tests.

/// A vector of three components.
pub type V3 = [f64; 3];

pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn scale(a: V3, k: f64) -> V3 {
    [a[0] * k, a[1] * k, a[2] * k]
}
pub fn sub(a: V3, b: V3) -> V3 {
    add(a, scale(b, -1.0))
}
pub fn norm(a: V3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// A JSON array of three numbers.
pub fn v3(v: &serde_json::Value) -> V3 {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|i| a[i].as_f64().unwrap())
}

/// An exact Kepler step by the universal variable, written here.
pub fn kepler(r0: V3, v0: V3, dt: f64, mu: f64) -> (V3, V3) {
    let (rn, vn) = (norm(r0), norm(v0));
    let alpha = 2.0 / rn - vn * vn / mu;
    let sigma = (r0[0] * v0[0] + r0[1] * v0[1] + r0[2] * v0[2]) / mu.sqrt();
    let mut x = mu.sqrt() * alpha.abs() * dt;
    let stumpff = |z: f64| -> (f64, f64) {
        if z > 1e-8 {
            (
                (1.0 - z.sqrt().cos()) / z,
                (z.sqrt() - z.sqrt().sin()) / z.powf(1.5),
            )
        } else {
            (0.5 - z / 24.0, 1.0 / 6.0 - z / 120.0)
        }
    };
    for _ in 0..80 {
        let z = alpha * x * x;
        let (c2, c3) = stumpff(z);
        let r = x * x * c2 + sigma * x * (1.0 - z * c3) + rn * (1.0 - z * c2);
        let t = (x * x * x * c3 + sigma * x * x * c2 + rn * x * (1.0 - z * c3)) / mu.sqrt();
        let step = (t - dt) * mu.sqrt() / r;
        x -= step;
        if step.abs() < 1e-14 * x.abs().max(1.0) {
            break;
        }
    }
    let z = alpha * x * x;
    let (c2, c3) = stumpff(z);
    let f = 1.0 - x * x * c2 / rn;
    let g = dt - x * x * x * c3 / mu.sqrt();
    let r = add(scale(r0, f), scale(v0, g));
    let rr = norm(r);
    let fd = mu.sqrt() / (rr * rn) * x * (z * c3 - 1.0);
    let gd = 1.0 - x * x * c2 / rr;
    (r, add(scale(r0, fd), scale(v0, gd)))
}
