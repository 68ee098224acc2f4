//! The parameters: APF (eq. 1–8), cat swarm (Algorithm 4) and the simulation's limits.

use super::{finite, positive, Ctx};
use crate::limits::short_number;
use crate::scenario::file::{ApfFile, CsaFile, SimFile};
use crate::scenario::{ApfParams, CsaParams, Fitness, InputError, Method, SeekCount, SimParams};

pub(super) fn build_apf(cx: &Ctx, a: &ApfFile) -> Result<ApfParams, InputError> {
    let d = ApfParams::default();
    let eta = finite(cx, "apf.eta", a.eta.unwrap_or(d.eta))?;
    if eta < 0.0 {
        return Err(cx.err(
            cx.key_line("eta"),
            "apf.eta",
            format!("must not be negative, is {}", short_number(eta)),
            "use 0 or more",
        ));
    }
    Ok(ApfParams {
        zeta: positive(cx, "apf.zeta", a.zeta.unwrap_or(d.zeta))?,
        d_goal: positive(cx, "apf.d_goal", a.d_goal.unwrap_or(d.d_goal))?,
        eta,
        q_star: positive(cx, "apf.q_star", a.q_star.unwrap_or(d.q_star))?,
    })
}

/// The cat swarm's parameters; what the file leaves out is the method's default (the paper's
/// for `method = "paper"`, see [`CsaParams::for_method`]).
pub(super) fn build_csa(cx: &Ctx, c: &CsaFile, method: Method) -> Result<CsaParams, InputError> {
    let d = CsaParams::for_method(method);
    let mr = finite(
        cx,
        "csa.mixture_ratio",
        c.mixture_ratio.unwrap_or(d.mixture_ratio),
    )?;
    if !(0.0..=1.0).contains(&mr) {
        return Err(cx.err(
            cx.key_line("mixture_ratio"),
            "csa.mixture_ratio",
            format!("must lie in [0, 1], is {}", short_number(mr)),
            "use a share between 0 and 1",
        ));
    }
    let smp = c.smp.unwrap_or(d.smp as i64);
    if !(1..=8).contains(&smp) {
        return Err(cx.err(
            cx.key_line("smp"),
            "csa.smp",
            format!("must be 1 to 8, is {smp}"),
            "a robot has eight directions: use 8 or fewer copies",
        ));
    }
    let cdc = c.cdc.unwrap_or(d.cdc as i64);
    if !(1..=2).contains(&cdc) {
        return Err(cx.err(
            cx.key_line("cdc"),
            "csa.cdc",
            format!("must be 1 or 2, is {cdc}"),
            "the workspace has 2 dimensions",
        ));
    }
    let srd = positive(cx, "csa.srd", c.srd.unwrap_or(d.srd))?;
    if srd > 1.0 {
        return Err(cx.err(
            cx.key_line("srd"),
            "csa.srd",
            format!(
                "must be at most 1 (a copy is one move away), is {}",
                short_number(srd)
            ),
            "use a value in (0, 1]",
        ));
    }
    Ok(CsaParams {
        mixture_ratio: mr,
        smp: smp as u32,
        srd,
        cdc: cdc as u32,
        spc: c.spc.unwrap_or(d.spc),
        count: match c.count.as_deref() {
            None => d.count,
            Some(name) => SeekCount::parse(name).ok_or_else(|| {
                cx.err(
                    cx.key_line("count"),
                    "csa.count",
                    format!("`{name}` is not a count"),
                    "use \"all\" (eq. 10 over every robot, the paper) or \"moving\" (over the robots not yet home)",
                )
            })?,
        },
        fitness: match c.fitness.as_deref() {
            None => d.fitness,
            Some(name) => Fitness::parse(name).ok_or_else(|| {
                cx.err(
                    cx.key_line("fitness"),
                    "csa.fitness",
                    format!("`{name}` is not a fitness"),
                    "use \"points\" (eq. 12 as written: points of the copy's path) or \"length\" (its length)",
                )
            })?,
        },
    })
}

pub(super) fn build_sim(cx: &Ctx, s: &SimFile) -> Result<SimParams, InputError> {
    let d = SimParams::default();
    let max_steps = s.max_steps.unwrap_or(d.max_steps as i64);
    if !(1..=10_000_000).contains(&max_steps) {
        return Err(cx.err(
            cx.key_line("max_steps"),
            "sim.max_steps",
            format!("must be 1 to 10000000, is {max_steps}"),
            "give a positive step budget",
        ));
    }
    let sep = finite(
        cx,
        "sim.robot_separation",
        s.robot_separation.unwrap_or(d.robot_separation),
    )?;
    let clear = finite(
        cx,
        "sim.obstacle_clearance",
        s.obstacle_clearance.unwrap_or(d.obstacle_clearance),
    )?;
    for (k, v) in [("robot_separation", sep), ("obstacle_clearance", clear)] {
        if v < 0.0 {
            return Err(cx.err(
                cx.key_line(k),
                format!("sim.{k}"),
                format!("must not be negative, is {}", short_number(v)),
                "use 0 or more",
            ));
        }
    }
    let moves = s.moves.unwrap_or(d.moves as i64);
    if moves != 4 && moves != 8 {
        return Err(cx.err(
            cx.key_line("moves"),
            "sim.moves",
            format!("must be 4 or 8, is {moves}"),
            "use 8 (the paper) or 4 (the MAPF benchmark)",
        ));
    }
    let method = match s.method.as_deref().map(|m| (m, Method::parse(m))) {
        None => Method::Catswarm,
        Some((_, Some(m))) => m,
        Some((other, None)) => {
            return Err(cx.err(
                cx.key_line("method"),
                "sim.method",
                format!("`{other}` is not a method"),
                "use \"catswarm\" (the default), \"reactive\" (without the fleet's joint plan) or \"paper\" (the paper's online phase alone)",
            ))
        }
    };
    Ok(SimParams {
        max_steps: max_steps as u32,
        robot_separation: sep,
        obstacle_clearance: clear,
        moves: moves as u8,
        method,
    })
}
