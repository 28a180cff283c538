//! `frame_audit._native`: the Rust half of the `frame_audit` Python package. Every answer
//! is the library's own (the tree, the checks, diagnosis, the bag audit, the recorder);
//! this crate only converts between numpy/Python objects and the library's types, and
//! releases the GIL while the library works.

mod bag;
mod check;
mod convert;
mod errors;
#[cfg(feature = "rerun")]
mod recorder;
mod spec;
mod tolerances;
mod transform;
mod tree;

use pyo3::prelude::*;

#[pymodule]
fn _native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(module)?;
    module.add_function(wrap_pyfunction!(bag::bag_audit_json, module)?)?;
    module.add_function(wrap_pyfunction!(bag::expand_bag_paths, module)?)?;
    module.add_function(wrap_pyfunction!(bag::fleet_report_json, module)?)?;
    module.add_class::<transform::PyTransform>()?;
    module.add_class::<tree::PyFrameTree>()?;
    module.add_function(wrap_pyfunction!(check::audit_transform_json, module)?)?;
    module.add_function(wrap_pyfunction!(check::audit_chain_json, module)?)?;
    module.add_function(wrap_pyfunction!(check::diagnose_json, module)?)?;
    module.add_function(wrap_pyfunction!(spec::spec_read, module)?)?;
    module.add_function(wrap_pyfunction!(tree::time_rust_lookups, module)?)?;
    #[cfg(feature = "rerun")]
    module.add_class::<recorder::PyRecorder>()?;
    // Whether this build has the recorder (the package's `rerun` feature).
    module.add("HAS_RECORDER", cfg!(feature = "rerun"))?;
    Ok(())
}
