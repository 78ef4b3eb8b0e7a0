//! Builds the validated scenario into the field (pending the field crate's API on this branch).

use super::ScenarioError;
use super::validate::{Checked, Ctx};

/// What building produced.
#[derive(Debug)]
pub(crate) struct Built;

/// Builds the field.
#[allow(clippy::unnecessary_wraps)]
pub(crate) fn build(_ctx: &Ctx<'_>, _checked: &Checked) -> Result<Built, ScenarioError> {
    Ok(Built)
}
