//! CSV fields as RFC 4180 has them: a field holding a comma, a quote, a line break or
//! surrounding blanks, or starting like a comment, is written in quotes (a quote doubled), so that a name such as
//! `sand, coarse` comes back whole; [`records`] reads such files back. Blank lines and lines
//! starting with `#` between records are skipped; blanks around unquoted fields are trimmed.

use std::borrow::Cow;

/// `field` as one CSV field: as it is, or quoted where a reader would split or trim it.
pub fn field(field: &str) -> Cow<'_, str> {
    if field.contains([',', '"', '\n', '\r']) || field.trim() != field || field.starts_with('#') {
        Cow::Owned(format!("\"{}\"", field.replace('"', "\"\"")))
    } else {
        Cow::Borrowed(field)
    }
}

/// One record: its fields, and the 1-based line of the text it starts on.
#[derive(Clone, Debug, PartialEq)]
pub struct Record<'a> {
    pub line: usize,
    pub fields: Vec<Cow<'a, str>>,
}

/// The records of `text` in order; a malformed quoted field ends them with an error that
/// names its line.
pub fn records(text: &str) -> Records<'_> {
    Records { rest: text, line: 1 }
}

pub struct Records<'a> {
    rest: &'a str,
    /// The line `rest` starts on.
    line: usize,
}

impl<'a> Records<'a> {
    /// Skips blank lines and comment lines; false at the end of the text.
    fn skip_comments(&mut self) -> bool {
        while !self.rest.is_empty() {
            let (first, tail) = self.rest.split_once('\n').unwrap_or((self.rest, ""));
            if !(first.trim().is_empty() || first.trim_start().starts_with('#')) {
                return true;
            }
            self.rest = tail;
            self.line += 1;
        }
        false
    }

    /// A quoted field from just after its opening quote: its text, and the bytes it took
    /// (closing quote included).
    fn quoted(&mut self, from: usize) -> Result<(String, usize), String> {
        let (bytes, start_line) = (self.rest.as_bytes(), self.line);
        let (mut out, mut i, mut seg) = (String::new(), from, from);
        while i < bytes.len() {
            match bytes[i] {
                b'"' if bytes.get(i + 1) == Some(&b'"') => {
                    out.push_str(&self.rest[seg..=i]);
                    i += 2;
                    seg = i;
                }
                b'"' => {
                    out.push_str(&self.rest[seg..i]);
                    return Ok((out, i + 1));
                }
                b'\n' => {
                    self.line += 1;
                    i += 1;
                }
                _ => i += 1,
            }
        }
        Err(format!("line {start_line}: a quoted field is never closed (a quote inside it must be doubled)"))
    }

    fn record(&mut self) -> Result<Record<'a>, String> {
        let rest: &'a str = self.rest;
        let bytes = rest.as_bytes();
        let mut record = Record { line: self.line, fields: Vec::new() };
        let mut i = 0;
        loop {
            let start = i;
            while i < bytes.len() && (bytes[i] == b' ' || bytes[i] == b'\t') {
                i += 1;
            }
            if bytes.get(i) == Some(&b'"') {
                let (text, end) = self.quoted(i + 1)?;
                i = end;
                while i < bytes.len() && matches!(bytes[i], b' ' | b'\t' | b'\r') {
                    i += 1;
                }
                record.fields.push(Cow::Owned(text));
            } else {
                i = rest[i..].find([',', '\n']).map_or(bytes.len(), |k| i + k);
                record.fields.push(Cow::Borrowed(rest[start..i].trim()));
            }
            match bytes.get(i) {
                Some(b',') => i += 1,
                Some(b'\n') => {
                    self.line += 1;
                    self.rest = &rest[i + 1..];
                    return Ok(record);
                }
                None => {
                    self.rest = "";
                    return Ok(record);
                }
                Some(_) => {
                    return Err(format!(
                        "line {}: text after the closing quote of a field (a quote inside a field must be \
                         doubled, and the whole field quoted)",
                        self.line
                    ))
                }
            }
        }
    }
}

impl<'a> Iterator for Records<'a> {
    type Item = Result<Record<'a>, String>;

    fn next(&mut self) -> Option<Self::Item> {
        if !self.skip_comments() {
            return None;
        }
        let r = self.record();
        if r.is_err() {
            self.rest = "";
        }
        Some(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Vec<(usize, Vec<String>)> {
        records(text).map(|r| r.map(|r| (r.line, r.fields.iter().map(|f| f.to_string()).collect())).unwrap()).collect()
    }

    #[test]
    fn quoted_names_come_back_whole() {
        let names = ["sand, coarse", "the \"fine\" sand", "two\nlines", " padded ", "#1", "plain", ""];
        let mut text = String::from("# a comment\nname,x\n");
        for n in names {
            text.push_str(&format!("{},1\n", field(n)));
        }
        let rows = read(&text);
        assert_eq!(rows[0], (2, vec!["name".to_string(), "x".to_string()]));
        let back: Vec<&str> = rows[1..].iter().map(|(_, f)| f[0].as_str()).collect();
        assert_eq!(back, names);
        assert!(rows[1..].iter().all(|(_, f)| f.len() == 2 && f[1] == "1"));
        // the record after the two-line name starts a line further on
        assert_eq!(rows.iter().map(|r| r.0).collect::<Vec<_>>(), [2, 3, 4, 5, 7, 8, 9, 10]);
        assert_eq!(field("plain"), "plain");
    }

    #[test]
    fn unquoted_fields_are_trimmed_and_crlf_is_a_line_break() {
        assert_eq!(
            read(" a , b\r\n\r\n\"c\" ,d\r\n"),
            [(1, vec!["a".into(), "b".into()]), (3, vec!["c".into(), "d".into()])]
        );
    }

    #[test]
    fn malformed_quotes_name_their_line() {
        let e = records("x\n\"open,1\n2\n").nth(1).unwrap().unwrap_err();
        assert!(e.starts_with("line 2: a quoted field is never closed"), "{e}");
        let e = records("x\n\"a\"b,1\n").nth(1).unwrap().unwrap_err();
        assert!(e.starts_with("line 2: text after the closing quote"), "{e}");
        assert_eq!(records("x\n\"a\"b,1\nc\n").count(), 2, "the records end at an error");
    }
}
