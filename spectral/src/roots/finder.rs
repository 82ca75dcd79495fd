//! The [`RootFinder`] trait.

use super::{Problem, Region, RootsResult};
use crate::error::SpectralError;

/// A root finder: one method of locating the roots of a [`Problem`] in a [`Region`].
///
/// The trait is object safe; [`crate::roots::finder_by_name`] returns any built-in finder as a
/// `Box<dyn RootFinder>`. See `docs/adding-a-solver.md` for adding one.
pub trait RootFinder: Send + Sync {
    /// The finder's name, as accepted by [`crate::roots::finder_by_name`].
    fn name(&self) -> &str;

    /// The roots of `problem` in the closed rectangle `region`.
    ///
    /// # Errors
    /// An invalid region, a problem the method does not apply to, or a budget that cannot be
    /// met. A result that merely fails to certify is not an error: it comes back with
    /// `certified == false` and its [`crate::roots::StopReason`].
    fn find(&self, problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError>;
}
