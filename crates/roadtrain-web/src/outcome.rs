//! What a run gives the page: a JSON document it reads (the summary, or drive.json) and the
//! result's files by name — the same bytes the command line writes into its directory —
//! which the page shows and offers as downloads, one by one or all in a zip.

use std::io::Write;

use anyhow::Result;
use roadtrain_report::output::Memory;
use wasm_bindgen::prelude::*;

/// A finished run: the document the page reads and the files it offers.
#[wasm_bindgen]
pub struct Outcome {
    document: String,
    files: Vec<(String, Vec<u8>)>,
}

impl Outcome {
    /// The outcome of the document `document` and the files written into `files`.
    pub fn new(document: String, files: Memory) -> Self {
        Outcome {
            document,
            files: files.into_files(),
        }
    }

    /// The files, as (name, bytes), in the order written.
    pub fn files(&self) -> &[(String, Vec<u8>)] {
        &self.files
    }
}

#[wasm_bindgen]
impl Outcome {
    /// The document (JSON): summary.json for an assessment or a manoeuvre, drive.json for a
    /// drive.
    pub fn document(&self) -> String {
        self.document.clone()
    }

    /// The files' names, in the order written.
    pub fn names(&self) -> Vec<String> {
        self.files.iter().map(|(n, _)| n.clone()).collect()
    }

    /// The file `name`'s text (every file of a result is UTF-8 text), if there is one.
    pub fn text(&self, name: &str) -> Option<String> {
        self.files
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, b)| String::from_utf8_lossy(b).into_owned())
    }

    /// Every file in one zip archive (deflated; the entries dated 1980-01-01, so the same
    /// run gives the same bytes).
    pub fn zip(&self) -> std::result::Result<Vec<u8>, JsError> {
        zip_files(&self.files).map_err(|e| JsError::new(&format!("{e:#}")))
    }
}

/// The files in one zip archive, in order.
pub fn zip_files(files: &[(String, Vec<u8>)]) -> Result<Vec<u8>> {
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    for (name, bytes) in files {
        zip.start_file(name.as_str(), options)?;
        zip.write_all(bytes)?;
    }
    Ok(zip.finish()?.into_inner())
}
