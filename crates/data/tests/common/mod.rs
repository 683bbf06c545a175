//! Helpers shared by the dataset tests (each test binary uses some of them).
#![allow(dead_code)]

use std::path::Path;

use arrow_array::{Array, ArrayRef, RecordBatch};

/// Rewrites one column of a parquet file.
pub fn replace_column(path: &Path, name: &str, column: impl Fn(&dyn Array) -> ArrayRef) {
    let file = std::fs::File::open(path).unwrap();
    let batches: Vec<RecordBatch> = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .unwrap()
        .build()
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    let schema = batches[0].schema();
    let i = schema.index_of(name).unwrap();
    let out = std::fs::File::create(path).unwrap();
    let mut w = parquet::arrow::ArrowWriter::try_new(out, schema.clone(), None).unwrap();
    for b in &batches {
        let mut cols: Vec<ArrayRef> = b.columns().to_vec();
        cols[i] = column(b.column(i).as_ref());
        w.write(&RecordBatch::try_new(schema.clone(), cols).unwrap()).unwrap();
    }
    w.close().unwrap();
}

/// Copies a folder and everything in it (regular files and folders).
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}
