//! Validation of a request and settings: every field finite, limits
//! consistent, states and settings in range, each refusal naming the
//! field, the value and the reason.

use super::{Limits, PlanError, PlanRequest, PlannerSettings};

fn invalid(field: &'static str, value: f64, reason: impl Into<String>) -> PlanError {
    PlanError::InvalidInput {
        field,
        value,
        reason: reason.into(),
    }
}

/// Checks every field of the request and the settings.
pub fn validate(request: &PlanRequest, settings: &PlannerSettings) -> Result<(), PlanError> {
    let ts = request.ts;
    finite("ts", ts)?;
    if ts <= 0.0 {
        return Err(invalid("ts", ts, "must be positive"));
    }
    validate_limits(&request.limits)?;
    validate_states(request)?;
    validate_settings(settings, &request.limits, ts)
}

/// `Ok` for a finite `value`, else the error naming `field`.
fn finite(field: &'static str, value: f64) -> Result<(), PlanError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, value, "must be a finite number"))
    }
}

/// The limits: finite, a velocity range, and accelerations both ways.
fn validate_limits(l: &Limits) -> Result<(), PlanError> {
    finite("limits.v_max", l.v_max)?;
    finite("limits.v_min", l.v_min)?;
    finite("limits.a_max", l.a_max)?;
    finite("limits.a_min", l.a_min)?;
    finite("limits.j_max", l.j_max)?;
    if l.v_max <= 0.0 {
        return Err(invalid("limits.v_max", l.v_max, "must be positive"));
    }
    if l.v_min >= l.v_max {
        return Err(invalid(
            "limits.v_min",
            l.v_min,
            format!("must be below limits.v_max = {}", l.v_max),
        ));
    }
    if l.a_max <= 0.0 {
        return Err(invalid("limits.a_max", l.a_max, "must be positive"));
    }
    if l.a_min >= 0.0 {
        return Err(invalid(
            "limits.a_min",
            l.a_min,
            "must be negative (the motion must be able to slow down)",
        ));
    }
    if l.j_max <= 0.0 {
        return Err(invalid("limits.j_max", l.j_max, "must be positive"));
    }
    Ok(())
}

/// The start and the goal: finite, and a goal within the limits and
/// reachable without reversing when reversing is forbidden.
fn validate_states(request: &PlanRequest) -> Result<(), PlanError> {
    let (start, goal, l) = (request.start, request.goal, &request.limits);
    finite("start.s", start.s)?;
    finite("start.v", start.v)?;
    finite("start.a", start.a)?;
    finite("goal.s", goal.s)?;
    finite("goal.v", goal.v)?;
    finite("goal.a", goal.a)?;
    if goal.v > l.v_max {
        return Err(invalid(
            "goal.v",
            goal.v,
            format!("is above limits.v_max = {}", l.v_max),
        ));
    }
    if goal.v < l.v_min {
        return Err(invalid(
            "goal.v",
            goal.v,
            format!("is below limits.v_min = {}", l.v_min),
        ));
    }
    if goal.a > l.a_max {
        return Err(invalid(
            "goal.a",
            goal.a,
            format!("is above limits.a_max = {}", l.a_max),
        ));
    }
    if goal.a < l.a_min {
        return Err(invalid(
            "goal.a",
            goal.a,
            format!("is below limits.a_min = {}", l.a_min),
        ));
    }
    if l.v_min >= 0.0 && goal.s < start.s {
        return Err(invalid(
            "goal.s",
            goal.s,
            format!(
                "lies behind start.s = {} while limits.v_min = {} forbids reversing",
                start.s, l.v_min
            ),
        ));
    }
    Ok(())
}

/// The settings, and the sampling period against the continuous-time
/// velocity limit.
fn validate_settings(settings: &PlannerSettings, l: &Limits, ts: f64) -> Result<(), PlanError> {
    if !(settings.tolerance.is_finite() && settings.tolerance > 0.0) {
        return Err(invalid(
            "settings.tolerance",
            settings.tolerance,
            "must be a positive finite number",
        ));
    }
    if settings.max_steps == 0 {
        return Err(invalid("settings.max_steps", 0.0, "must be at least 1"));
    }
    if settings.continuous_velocity_limit {
        let shrink = l.j_max * ts * ts / 8.0;
        if l.v_max - shrink <= l.v_min + shrink {
            return Err(invalid(
                "ts",
                ts,
                format!(
                    "is too long for settings.continuous_velocity_limit: j_max Ts^2/8 = {shrink} \
                     leaves no velocity range"
                ),
            ));
        }
    }
    Ok(())
}
