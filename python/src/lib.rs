//! `frame_audit._native`: the Rust half of the `frame_audit` Python package. Every answer
//! is the library's own (the tree, the checks, diagnosis, the bag audit, the recorder);
//! this crate only converts between numpy/Python objects and the library's types, and
//! releases the GIL while the library works.

mod bag;
mod errors;
mod tolerances;

use pyo3::prelude::*;

#[pymodule]
fn _native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(module)?;
    module.add_function(wrap_pyfunction!(bag::bag_audit_json, module)?)?;
    module.add_function(wrap_pyfunction!(bag::expand_bag_paths, module)?)?;
    module.add_function(wrap_pyfunction!(bag::fleet_report_json, module)?)?;
    Ok(())
}
