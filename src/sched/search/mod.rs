//! How a plan is made: dispatching rules (`dispatch`), the GA (`ga`) with tabu-search local
//! search (`tabu`), the robust memetic search by an SAA objective (`robust`), the exact branch
//! and bound (`bnb`), and `solve`, the one entry point that plans an instance by any method
//! (a learned policy reached through its `Planner` trait).
//!
//! Imports every other room; none imports it.

pub mod bnb;
pub mod dispatch;
pub mod ga;
pub mod robust;
pub mod solve;
pub mod tabu;
