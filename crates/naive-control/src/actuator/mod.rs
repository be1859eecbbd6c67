//! The actuator chain between the controller's command and the plant (conventions §3.7):
//! rate limit → backlash → dead zone → relay → the plant's unit saturation `sat_1` of (1),
//! which is always on and always last.
//!
//! Blocks with memory (rate limit, backlash) update once per integration step from the command
//! at the step's start and hold their output over the step, starting at `y = u(0)`; static
//! blocks (dead zone, relay) apply at every RK4 stage. A controller's own states are driven by
//! its command, never by the actuator's output.

mod backlash;
mod rate_limit;
mod static_blocks;

pub use backlash::Backlash;
pub use rate_limit::RateLimit;
pub use static_blocks::{relay, DeadZone};

/// `sat_1(u)`, the unit saturation of (1).
#[inline(always)]
pub fn unit_saturation(u: f64) -> f64 {
    // `clamp` passes NaN through, so a poisoned command is seen as a non-finite (diverged)
    // run, and compiles to branch-free min/max.
    u.clamp(-1.0, 1.0)
}

/// The input nonlinearities of one experiment (each optional; the nominal chain is empty).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorChain {
    /// slew-rate limit
    pub rate_limit: Option<RateLimit>,
    /// backlash
    pub backlash: Option<Backlash>,
    /// dead zone
    pub dead_zone: Option<DeadZone>,
    /// on/off actuator
    pub relay: bool,
}

/// The memory of the chain's stateful blocks.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorMemory {
    rate_output: f64,
    backlash_output: f64,
    started: bool,
}

impl ActuatorChain {
    /// The nominal chain: nothing before the unit saturation.
    pub const NONE: ActuatorChain = ActuatorChain {
        rate_limit: None,
        backlash: None,
        dead_zone: None,
        relay: false,
    };

    /// Whether any block holds state (then the applied input is held over each step).
    #[inline(always)]
    pub fn has_memory(&self) -> bool {
        self.rate_limit.is_some() || self.backlash.is_some()
    }

    /// Whether the chain is empty.
    pub fn is_empty(&self) -> bool {
        *self == Self::NONE
    }

    /// Update the stateful blocks with the command `u` at a step's start, `elapsed` seconds
    /// after the previous update; returns their output, held over the step.
    #[inline]
    pub fn update(&self, memory: &mut ActuatorMemory, u: f64, elapsed: f64) -> f64 {
        if !memory.started {
            memory.started = true;
            memory.rate_output = u;
            memory.backlash_output = u;
            return u;
        }
        let mut y = u;
        if let Some(rate) = &self.rate_limit {
            memory.rate_output = rate.step(memory.rate_output, y, elapsed);
            y = memory.rate_output;
        }
        if let Some(backlash) = &self.backlash {
            memory.backlash_output = backlash.step(memory.backlash_output, y);
            y = memory.backlash_output;
        }
        y
    }

    /// The static blocks and the unit saturation: the force the plant receives for the
    /// (held or stage) signal `v`.
    #[inline(always)]
    pub fn apply(&self, v: f64) -> f64 {
        let mut y = v;
        if let Some(zone) = &self.dead_zone {
            y = zone.apply(y);
        }
        if self.relay {
            y = relay(y);
        }
        unit_saturation(y)
    }
}

impl ActuatorMemory {
    /// The held output of the stateful blocks (the last block's).
    pub fn output(&self, chain: &ActuatorChain) -> f64 {
        if chain.backlash.is_some() {
            self.backlash_output
        } else {
            self.rate_output
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nominal_chain_is_the_unit_saturation() {
        let chain = ActuatorChain::NONE;
        assert!(chain.is_empty() && !chain.has_memory());
        assert_eq!(chain.apply(3.0), 1.0);
        assert_eq!(chain.apply(-0.4), -0.4);
        assert!(chain.apply(f64::NAN).is_nan());
    }

    #[test]
    fn memory_starts_at_the_first_command_then_limits() {
        let chain = ActuatorChain {
            rate_limit: Some(RateLimit::new(1.0).unwrap()),
            ..ActuatorChain::NONE
        };
        let mut memory = ActuatorMemory::default();
        assert_eq!(chain.update(&mut memory, 2.0, 0.1), 2.0);
        let y = chain.update(&mut memory, -2.0, 0.1);
        assert!((y - 1.9).abs() < 1e-12);
        assert_eq!(chain.apply(y), 1.0);
    }

    #[test]
    fn relay_after_dead_zone_is_zero_inside_the_zone() {
        let chain = ActuatorChain {
            dead_zone: Some(DeadZone::new(0.1).unwrap()),
            relay: true,
            ..ActuatorChain::NONE
        };
        assert_eq!(chain.apply(0.05), 0.0);
        assert_eq!(chain.apply(0.2), 1.0);
        assert_eq!(chain.apply(-0.2), -1.0);
    }
}
