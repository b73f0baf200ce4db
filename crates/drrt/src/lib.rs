//! # drrt — composite search over the robots' roadmaps
//!
//! Not built yet (issue 3). This crate will hold Step 4 of the refinement:
//! a multi-modal discrete RRT over the implicit tensor product of the robots'
//! `prm` roadmaps (a robot moves on to its next roadmap when it reaches a
//! goal), with held objects moving with their robot, the ordering constraints
//! ≺ respected, time derived from velocity limits, and a synchronous mode for
//! the baseline.
