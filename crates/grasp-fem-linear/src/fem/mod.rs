//! The cubic B-spline finite element method of the paper, Sections V-A to V-C.
