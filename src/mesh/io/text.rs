//! Line and token helpers shared by the text formats (OBJ, OFF, ASCII PLY and STL).
//!
//! Text is handled as bytes: files in the wild carry Latin-1 comments and names, which
//! must not make a reader fail. Only numbers need to be ASCII.

use super::parse_error;
use crate::Result;
use std::path::Path;

/// Lines of `bytes` with their 1-based numbers, without the `\n` or `\r\n` ending.
pub(crate) fn lines(bytes: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    bytes.split(|&b| b == b'\n').enumerate().map(|(i, l)| {
        let l = l.strip_suffix(b"\r").unwrap_or(l);
        (i + 1, l)
    })
}

/// Whitespace-separated tokens of a line.
pub(crate) fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
}

/// The line without a `#` comment.
pub(crate) fn strip_comment(line: &[u8]) -> &[u8] {
    match line.iter().position(|&b| b == b'#') {
        Some(i) => &line[..i],
        None => line,
    }
}

/// Number of newline characters in `bytes` (an upper bound helper for header counts).
pub(crate) fn count_lines(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b == b'\n').count() + 1
}

/// Context for error messages of one text file.
#[derive(Clone, Copy)]
pub(crate) struct Ctx<'a> {
    pub path: &'a Path,
    pub line: usize,
}

impl Ctx<'_> {
    /// A parse error at the current line.
    pub fn err(&self, msg: impl Into<String>) -> crate::Error {
        parse_error(self.path, Some(self.line), msg)
    }

    /// Parses a float token; `what` names it in the error.
    pub fn f32(&self, tok: Option<&[u8]>, what: &str) -> Result<f32> {
        let tok = tok.ok_or_else(|| self.err(format!("missing {what}")))?;
        parse_f32(tok).ok_or_else(|| self.err(format!("{what}: `{}` is not a number", show(tok))))
    }

    /// Parses an unsigned integer token.
    pub fn usize(&self, tok: Option<&[u8]>, what: &str) -> Result<usize> {
        let tok = tok.ok_or_else(|| self.err(format!("missing {what}")))?;
        std::str::from_utf8(tok)
            .ok()
            .and_then(|s| s.parse::<usize>().ok())
            .ok_or_else(|| {
                self.err(format!(
                    "{what}: `{}` is not a non-negative integer",
                    show(tok)
                ))
            })
    }
}

/// Parses an f32 (accepting `nan`, `inf` and friends, which validation reports later).
pub(crate) fn parse_f32(tok: &[u8]) -> Option<f32> {
    std::str::from_utf8(tok).ok()?.parse::<f32>().ok()
}

/// A token for an error message: lossy UTF-8, shortened.
pub(crate) fn show(tok: &[u8]) -> String {
    let s = String::from_utf8_lossy(tok);
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.into_owned()
    }
}
