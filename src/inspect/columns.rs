//! One chunk's columns read by name, row by row. A missing column, a null cell or a cell
//! of another type reads as `None`, never as a panic: the file may come from anywhere.

use rerun::external::arrow::array::{
    Array as _, Float64Array, Int64Array, LargeStringArray, StringArray,
};
use rerun::log::Chunk;

/// A chunk seen as a table: row `i`'s value of a named component, and its times.
pub(crate) struct Table<'a> {
    chunk: &'a Chunk,
}

impl<'a> Table<'a> {
    pub(crate) fn new(chunk: &'a Chunk) -> Table<'a> {
        Table { chunk }
    }

    pub(crate) fn rows(&self) -> usize {
        self.chunk.num_rows()
    }

    /// A chunk logged static: it holds at every time and has no timeline.
    pub(crate) fn is_static(&self) -> bool {
        self.chunk.is_static()
    }

    pub(crate) fn has(&self, component: &'static str) -> bool {
        self.chunk
            .components()
            .get_array(component.into())
            .is_some()
    }

    fn cell(
        &self,
        component: &'static str,
        row: usize,
    ) -> Option<std::sync::Arc<dyn rerun::external::arrow::array::Array>> {
        let list = self.chunk.components().get_array(component.into())?;
        if row >= list.len() || list.is_null(row) {
            return None;
        }
        Some(list.value(row))
    }

    /// The first string of the cell.
    pub(crate) fn text(&self, component: &'static str, row: usize) -> Option<String> {
        let cell = self.cell(component, row)?;
        if cell.is_empty() || cell.is_null(0) {
            return None;
        }
        if let Some(strings) = cell.as_any().downcast_ref::<StringArray>() {
            return Some(strings.value(0).to_owned());
        }
        cell.as_any()
            .downcast_ref::<LargeStringArray>()
            .map(|strings| strings.value(0).to_owned())
    }

    /// Every string of the cell (a batch of labels), nulls left out.
    pub(crate) fn texts(&self, component: &'static str, row: usize) -> Vec<String> {
        let Some(cell) = self.cell(component, row) else {
            return Vec::new();
        };
        if let Some(strings) = cell.as_any().downcast_ref::<StringArray>() {
            return strings.iter().flatten().map(str::to_owned).collect();
        }
        cell.as_any()
            .downcast_ref::<LargeStringArray>()
            .map(|strings| strings.iter().flatten().map(str::to_owned).collect())
            .unwrap_or_default()
    }

    pub(crate) fn f64(&self, component: &'static str, row: usize) -> Option<f64> {
        let cell = self.cell(component, row)?;
        let values = cell.as_any().downcast_ref::<Float64Array>()?;
        (!values.is_empty() && !values.is_null(0)).then(|| values.value(0))
    }

    pub(crate) fn i64(&self, component: &'static str, row: usize) -> Option<i64> {
        let cell = self.cell(component, row)?;
        let values = cell.as_any().downcast_ref::<Int64Array>()?;
        (!values.is_empty() && !values.is_null(0)).then(|| values.value(0))
    }

    /// Row `row`'s time on `timeline`, `None` for static rows or a missing timeline.
    pub(crate) fn time(&self, timeline: &'static str, row: usize) -> Option<i64> {
        let column = self.chunk.timelines().get(&timeline.into())?;
        column.times_raw().get(row).copied()
    }
}
