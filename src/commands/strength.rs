//! `grasp strength`: how hard one grasp can be squeezed before it is lost (large deformation).

use grasp_fem_linear::ContactModel;
use grasp_fem_nonlinear::{NonlinearModel, Support};
use grasp_synth::{Strength, StrengthError, StrengthLimit, StrengthParams};
use serde::Serialize;

use crate::error::Error;
use crate::format::Shape;
use crate::numfmt::sig;

/// Elements of the nonlinear mesh when none are given.
pub const DEFAULT_ELEMENTS: usize = 64;
/// Most elements accepted (every strength costs tens of nonlinear solves).
pub const MAX_ELEMENTS: usize = 4096;

/// What to compute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrengthRequest {
    /// Arc length of q (file units).
    pub s_q: f64,
    /// Arc length of p (file units).
    pub s_p: f64,
    /// Contact model.
    pub contact: ContactModel,
    /// Elements of the nonlinear mesh.
    pub elements: usize,
    /// Largest dimensionless force F L² / EI searched.
    pub max_load: f64,
}

/// One force step of the followed grasp, in file units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrengthPointOut {
    /// Force (N).
    pub force: f64,
    /// Root p (arc length).
    pub s_p: f64,
    /// (G2) offset there.
    pub offset: f64,
    /// (p̃ − p)·u / |pq|.
    pub along: f64,
    /// Smaller deformed cone margin (rad).
    pub deformed_margin: f64,
    /// Largest fibre strain.
    pub max_strain: f64,
}

/// The report of `grasp strength`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrengthReport {
    /// Shape name.
    pub name: String,
    /// Units of every length.
    pub units: &'static str,
    /// Contact model.
    pub contact: &'static str,
    /// Elements of the nonlinear mesh.
    pub elements: usize,
    /// Friction coefficient.
    pub friction: f64,
    /// EI / L² (N): the force unit of the dimensionless loads.
    pub force_unit: f64,
    /// Arc length of q.
    pub s_q: f64,
    /// Arc length of p given.
    pub s_p: f64,
    /// F* (N).
    pub strength: f64,
    /// F* L² / EI.
    pub strength_load: f64,
    /// Force (N) at which the grasp was found lost.
    pub fails_at: f64,
    /// What ends it.
    pub limited_by: &'static str,
    /// True when F* is only a lower bound: the solver gave up (`solver_failure`) before any
    /// verdict on the grasp.
    pub lower_bound: bool,
    /// Force (N) of the critical point the solver located, for `bifurcation` and
    /// `instability` (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_force: Option<f64>,
    /// |u · φ(p)| / |φ(p)| of its critical mode (below 1e-3: a bifurcation), when classified.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_load_alignment: Option<f64>,
    /// Root p at F*.
    pub s_p_at_limit: f64,
    /// Its shift from the given p (arc length).
    pub shift_at_limit: f64,
    /// Tolerance on |offset| for the placement held fixed.
    pub offset_tolerance: f64,
    /// Force (N) at which the fixed placement's offset reaches it (absent if it does not).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fixed_tolerance_force: Option<f64>,
    /// Largest force (N) the fixed placement's path was solved to.
    pub fixed_searched_to: f64,
    /// The followed root, by force.
    pub path: Vec<StrengthPointOut>,
    /// Nonlinear solves used.
    pub solves: usize,
}

/// Checks the request and builds the nonlinear model.
///
/// # Errors
/// [`Error::Request`] for a bad mesh size or load.
pub fn nonlinear_model(
    shape: &Shape,
    contact: ContactModel,
    elements: usize,
) -> Result<NonlinearModel, Error> {
    if elements > MAX_ELEMENTS {
        return Err(Error::request(
            "elements",
            format!("{elements} is more than the {MAX_ELEMENTS} supported"),
        ));
    }
    NonlinearModel::new(
        shape.contour.clone(),
        shape.material,
        elements,
        Support::from(contact),
    )
    .map_err(|e| strength_error(e.into()))
}

/// Strength parameters for a request's largest load (the friction coefficient is the
/// shape's, passed to each strength).
///
/// # Errors
/// [`Error::Request`] for a load that is not finite and positive.
pub fn params(max_load: f64) -> Result<StrengthParams, Error> {
    if !(max_load.is_finite() && max_load > 0.0 && max_load <= 1e6) {
        return Err(Error::request(
            "max_load",
            format!("must be in (0, 1e6], got {max_load}"),
        ));
    }
    Ok(StrengthParams {
        max_load,
        ..StrengthParams::default()
    })
}

/// A strength error as the facade's: the layer's own error when the nonlinear model or the
/// synthesis refused or failed (so the command names the option behind it), otherwise
/// [`Error::Strength`].
pub fn strength_error(e: StrengthError) -> Error {
    match e {
        StrengthError::Nonlinear(n) => Error::Nonlinear(n),
        StrengthError::Synth(s) => Error::Synth(s),
        other => Error::Strength(other),
    }
}

/// The strength of one placement.
///
/// # Errors
/// [`Error::Request`] for bad arc lengths, mesh or load; the layers' errors otherwise.
pub fn strength(shape: &Shape, req: &StrengthRequest) -> Result<StrengthReport, Error> {
    let l_file = shape.units.from_si(shape.contour.perimeter());
    for (name, v) in [("s_q", req.s_q), ("s_p", req.s_p)] {
        if !(v.is_finite() && v.abs() <= 1e3 * l_file) {
            return Err(Error::request(
                name,
                format!("must be a finite arc length within 1000 perimeters, got {v}"),
            ));
        }
    }
    let c = &shape.contour;
    let s_q = c.wrap(shape.units.to_si(req.s_q));
    let s_p = c.wrap(shape.units.to_si(req.s_p));
    let model = nonlinear_model(shape, req.contact, req.elements)?;
    let params = params(req.max_load)?;
    let st =
        grasp_synth::strength(&model, s_q, s_p, shape.friction, &params).map_err(strength_error)?;
    Ok(report(shape, req.contact, req.elements, &params, &st))
}

/// The report of one strength, in file units.
pub fn report(
    shape: &Shape,
    contact: ContactModel,
    elements: usize,
    params: &StrengthParams,
    st: &Strength,
) -> StrengthReport {
    let u = shape.units;
    let l = shape.contour.perimeter();
    let unit = shape.material.bending_stiffness() / (l * l);
    StrengthReport {
        name: shape.name.clone(),
        units: u.symbol(),
        contact: contact.name(),
        elements,
        friction: shape.friction,
        force_unit: unit,
        s_q: u.from_si(st.s_q),
        s_p: u.from_si(st.s_p),
        strength: st.force,
        strength_load: st.force / unit,
        fails_at: st.fails_at,
        limited_by: st.limited_by.name(),
        lower_bound: st.limited_by == StrengthLimit::SolverFailure,
        critical_force: st.critical.map(|c| c.force),
        critical_load_alignment: st.critical.and_then(|c| c.load_alignment),
        s_p_at_limit: u.from_si(st.s_p_at_limit),
        shift_at_limit: u.from_si(st.shift_at_limit),
        offset_tolerance: params.offset_tolerance,
        fixed_tolerance_force: st.fixed.force,
        fixed_searched_to: st.fixed.searched_to,
        path: st
            .path
            .iter()
            .map(|p| StrengthPointOut {
                force: p.force,
                s_p: u.from_si(shape.contour.wrap(p.s_p)),
                offset: p.offset,
                along: p.along,
                deformed_margin: p.deformed_margin,
                max_strain: p.max_strain,
            })
            .collect(),
        solves: st.solves,
    }
}

/// Plain-text summary.
pub fn strength_text(r: &StrengthReport) -> String {
    let u = r.units;
    let mut s = format!(
        "{}: grasp s_q = {} {u}, s_p = {} {u} ({} contacts, {} elements, mu = {})\n",
        r.name,
        sig(r.s_q),
        sig(r.s_p),
        r.contact,
        r.elements,
        sig(r.friction)
    );
    s += &if r.lower_bound {
        format!(
            "strength F* >= {} N (F* L^2/EI >= {}): a lower bound, the solver gave up at {} N \
             without a verdict (solver_failure)\n",
            sig(r.strength),
            sig(r.strength_load),
            sig(r.fails_at)
        )
    } else {
        format!(
            "strength F* = {} N (F* L^2/EI = {}), lost by {} at {} N\n",
            sig(r.strength),
            sig(r.strength_load),
            r.limited_by,
            sig(r.fails_at)
        )
    };
    if let Some(f) = r.critical_force {
        s += &format!("critical point located by the solver at {} N\n", sig(f));
    }
    s += &format!(
        "root p at F*: s_p = {} {u} (shift {} {u})\n",
        sig(r.s_p_at_limit),
        sig(r.shift_at_limit)
    );
    s += &match r.fixed_tolerance_force {
        Some(f) => format!(
            "placement held fixed: |offset| reaches {} at {} N\n",
            sig(r.offset_tolerance),
            sig(f)
        ),
        None => format!(
            "placement held fixed: |offset| stays below {} up to {} N\n",
            sig(r.offset_tolerance),
            sig(r.fixed_searched_to)
        ),
    };
    s += &format!("{} nonlinear solves\n", r.solves);
    s
}
