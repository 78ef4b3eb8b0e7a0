//! What a planner does with the outcome of an LQ solve (`ocp_lq::Status` or an `LqError`).

use ocp_lq::{LqError, Status as LqStatus};

/// The planner's response to one LQ solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// Follow the solution's policy: it is the optimum ([`LqStatus::Solved`]), the paper's
    /// clipped rollout ([`LqStatus::Clipped`]), or the last interior-point iterate
    /// ([`LqStatus::MaxIterations`]: a problem the bound and the terminal condition barely
    /// admit, whose policy is still that of a Riccati factorisation; the rollout on the true
    /// field judges it).
    Follow,
    /// Solve again with the terminal equality relaxed to a heavy terminal cost: the exact
    /// problem is infeasible, the interior point broke down on it (its policy is not
    /// meaningful), or the solver refused it.
    Relax,
    /// No policy to follow and nothing left to relax: this run stops here.
    Stop,
}

/// The response to `outcome`, the result of a solve whose terminal condition is an equality
/// (`exact`) or already the relaxed terminal cost.
pub(crate) fn verdict(outcome: Result<LqStatus, &LqError>, exact: bool) -> Verdict {
    match outcome {
        Ok(LqStatus::Solved | LqStatus::Clipped | LqStatus::MaxIterations) => Verdict::Follow,
        Ok(LqStatus::Infeasible | LqStatus::NumericalError) | Err(_) if exact => Verdict::Relax,
        Ok(LqStatus::Infeasible | LqStatus::NumericalError) | Err(_) => Verdict::Stop,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_meaningful_policies_are_followed_and_failures_of_the_relaxed_problem_stop() {
        // (status, verdict on the exact problem, verdict on the relaxed one)
        let table = [
            (LqStatus::Solved, Verdict::Follow, Verdict::Follow),
            (LqStatus::Clipped, Verdict::Follow, Verdict::Follow),
            (LqStatus::MaxIterations, Verdict::Follow, Verdict::Follow),
            (LqStatus::Infeasible, Verdict::Relax, Verdict::Stop),
            (LqStatus::NumericalError, Verdict::Relax, Verdict::Stop),
        ];
        for (status, exact, relaxed) in table {
            assert_eq!(verdict(Ok(status), true), exact, "{status:?}, exact");
            assert_eq!(verdict(Ok(status), false), relaxed, "{status:?}, relaxed");
        }
        let refused = LqError::ZeroHorizon;
        assert_eq!(verdict(Err(&refused), true), Verdict::Relax);
        assert_eq!(verdict(Err(&refused), false), Verdict::Stop);
    }
}
