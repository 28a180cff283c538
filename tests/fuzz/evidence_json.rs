//! Any bytes as evidence: as a standalone evidence JSON, a typed error or a record that
//! writes and reads back the same; as the evidence rows of a recording (one
//! `entity<TAB>json` pair per line), a typed error or a record, never a panic; a record
//! that reads turns into rows that assemble back into it.

use frame_audit::evidence::EvidenceRecord;
use frame_audit::evidence::rows::assemble;
use frame_audit::evidence::rows::{self, RowWriter};

pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(record) = EvidenceRecord::from_json(text) {
        // JSON holds no NaN, so what was read writes.
        let written = record.to_json().expect("a record read from JSON writes");
        let again = EvidenceRecord::from_json(&written).expect("a written record reads");
        assert_eq!(again, record);
        let mut writer = RowWriter::new();
        let mut file = vec![(
            rows::ENTITY_RUN,
            RowWriter::header(&record).expect("header"),
        )];
        for lookup in &record.lookups {
            let lookup_rows = writer
                .lookup(lookup)
                .expect("a lookup read from JSON writes");
            file.extend(lookup_rows.into_iter().map(|r| (r.entity, r.json)));
        }
        let assembled = assemble(file.iter().map(|(e, j)| (*e, j.as_str())))
            .expect("rows of a record assemble");
        assert_eq!(assembled.lookups.len(), record.lookups.len());
    }
    let pairs: Vec<(&str, &str)> = text
        .lines()
        .filter_map(|line| line.split_once('\t'))
        .collect();
    let _ = assemble(pairs);
}
