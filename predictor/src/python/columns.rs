//! Small constructors for the Arrow columns of protocol tables.

use arrow::array::{
    ArrayRef, BooleanArray, FixedSizeListArray, Float64Array, Int32Array, ListArray, RecordBatch,
    StringArray, UInt32Array,
};
use arrow::buffer::OffsetBuffer;
use arrow::datatypes::{DataType, Field};
use std::sync::Arc;

/// A float64 column.
pub fn f64s(v: Vec<f64>) -> ArrayRef {
    Arc::new(Float64Array::from(v))
}

/// An int8 column (codes).
pub fn i8s(v: Vec<i8>) -> ArrayRef {
    Arc::new(arrow::array::Int8Array::from(v))
}

/// An int32 column (indices; -1 = none).
pub fn i32s(v: Vec<i32>) -> ArrayRef {
    Arc::new(Int32Array::from(v))
}

/// A uint32 column.
pub fn u32s(v: Vec<u32>) -> ArrayRef {
    Arc::new(UInt32Array::from(v))
}

/// A boolean column.
pub fn bools(v: Vec<bool>) -> ArrayRef {
    Arc::new(BooleanArray::from(v))
}

/// A string column.
pub fn strs<S: AsRef<str>>(v: &[S]) -> ArrayRef {
    Arc::new(StringArray::from_iter_values(v.iter().map(|s| s.as_ref())))
}

/// A column of (x, y) pairs (fixed-size lists of 2 float64) from the
/// flattened pairs.
pub fn xy_pairs(flat: Vec<f64>) -> ArrayRef {
    Arc::new(FixedSizeListArray::new(
        Arc::new(Field::new_list_field(DataType::Float64, false)),
        2,
        Arc::new(Float64Array::from(flat)),
        None,
    ))
}

/// A list-of-float64 column from one list per row.
pub fn f64_lists(rows: &[Vec<f64>]) -> ArrayRef {
    let values: Vec<f64> = rows.iter().flatten().copied().collect();
    list(
        rows.iter().map(Vec::len),
        Arc::new(Float64Array::from(values)),
        DataType::Float64,
    )
}

/// A list-of-int32 column from one list per row.
pub fn i32_lists(rows: &[Vec<i32>]) -> ArrayRef {
    let values: Vec<i32> = rows.iter().flatten().copied().collect();
    list(
        rows.iter().map(Vec::len),
        Arc::new(Int32Array::from(values)),
        DataType::Int32,
    )
}

fn list(lens: impl Iterator<Item = usize>, values: ArrayRef, item: DataType) -> ArrayRef {
    Arc::new(ListArray::new(
        Arc::new(Field::new_list_field(item, false)),
        OffsetBuffer::from_lengths(lens),
        values,
        None,
    ))
}

/// A table from named columns of equal length.
pub fn table(columns: Vec<(&str, ArrayRef)>) -> RecordBatch {
    RecordBatch::try_from_iter(columns).expect("protocol tables have columns of equal length")
}
