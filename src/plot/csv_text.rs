//! CSV text, written by one writer (the `csv` crate) for every CSV the tool
//! writes: the graphs' series, the summary charts' and the keyframe
//! studies' figures. A field holding a comma, a quote or a line break is
//! quoted, with its quotes doubled (RFC 4180); rows end in `\n`.

/// CSV text: the header row, then each row.
pub fn csv_text<S: AsRef<str>>(
    header: &[S],
    rows: impl IntoIterator<Item = Vec<String>>,
) -> String {
    let mut writer = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .flexible(true)
        .from_writer(Vec::new());
    let header: Vec<&str> = header.iter().map(AsRef::as_ref).collect();
    // Writing to memory cannot fail.
    let _ = writer.write_record(&header);
    for row in rows {
        let _ = writer.write_record(&row);
    }
    let bytes = writer.into_inner().unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::csv_text;

    #[test]
    fn a_field_with_a_comma_or_a_quote_is_quoted() {
        let text = csv_text(
            &["frame", "my \"best\", v2"],
            [vec!["0".to_string(), "1.5".to_string()]],
        );
        assert_eq!(text, "frame,\"my \"\"best\"\", v2\"\n0,1.5\n");
    }
}
