//! Helpers the unit tests of the fused kernels share.

use burn::tensor::Tensor;

/// A tensor's values as f32.
pub fn values<const D: usize>(x: Tensor<D>) -> Vec<f32> {
    crate::tensor_to_vec(x).expect("f32")
}

/// `a` and `b` agree within `tol`, relative to `1 + |b|`, element by element.
pub fn assert_close(what: &str, a: &[f32], b: &[f32], tol: f32) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * (1.0 + y.abs()),
            "{what}[{i}]: {x} vs {y}"
        );
    }
}
