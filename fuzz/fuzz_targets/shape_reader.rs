//! Any bytes as a shape file: the reader, the curve constructions (B-spline, interpolation,
//! fit, SVG path) and the `grasp shape` report must return an answer or a typed error, never
//! panic, hang or report a non-finite number.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    grasp::format::check_shape_bytes(data);
});
