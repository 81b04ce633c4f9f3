//! Unit tests of the picture writer and the figures.

use super::figures::split_wraps;
use super::*;
use std::f64::consts::PI;

fn circle_points(r: f64, n: usize) -> Vec<Point> {
    (0..n)
        .map(|k| {
            let a = 2.0 * PI * k as f64 / n as f64;
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

#[test]
fn ticks_are_nice_and_cover_the_range() {
    assert_eq!(
        nice_ticks(0.0, 10.0, 5),
        vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
    );
    let t = nice_ticks(0.0, 31.4159, 6);
    assert_eq!(t.first(), Some(&0.0));
    assert!(t.windows(2).all(|w| (w[1] - w[0] - 5.0).abs() < 1e-12));
    assert_eq!(tick_label(2.5), "2.5");
    assert_eq!(tick_label(10.0), "10");
    // A 0.2 mm part in metres: ticks keep their digits.
    assert_eq!(tick_label(0.0002), "0.0002");
    assert_eq!(tick_label(5e-5), "5e-5");
    assert_eq!(tick_label(-0.0), "0");
}

#[test]
fn svg_is_deterministic_and_renders_to_png() {
    let scene = ShapeScene {
        title: "circle <r = 1>".into(),
        outline: circle_points(1.0, 64),
        origin: [1.0, 0.0],
        direction: ([0.9, 0.0], [0.9, 0.3]),
        inflections: vec![],
        extremes: vec![([1.0, 0.0], "κ max 1 1/m".into())],
        notes: vec!["fit: max error 1e-3 m".into()],
    };
    let a = shape_figure(&scene).to_svg();
    assert_eq!(a, shape_figure(&scene).to_svg());
    assert!(a.contains("&lt;r = 1&gt;"));
    let png = shape_figure(&scene).to_png();
    #[cfg(feature = "png")]
    assert_eq!(&png.unwrap()[1..4], b"PNG");
    #[cfg(not(feature = "png"))]
    assert!(matches!(png, Err(crate::Error::Render { .. })));
}

#[test]
fn wrapped_branches_are_split() {
    let pts = [[9.0, 1.0], [9.9, 1.1], [0.1, 1.2], [1.0, 1.3]];
    assert_eq!(split_wraps(&pts, 10.0).len(), 2);
}
