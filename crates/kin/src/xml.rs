//! A first pass over a URDF's XML before urdf-rs sees it.
//!
//! urdf-rs parses, rewrites and re-parses the document recursively (RustyXML,
//! then serde-xml-rs), so 20,000 nested elements overflow the stack, and its
//! errors for some malformed files say nothing useful ("No elements found"
//! without a line, a raw `XmlEvent` for an empty `<geometry/>`). This pass
//! reads the document once, iteratively and without building a tree, and
//! refuses with a line number: nesting deeper than
//! [`MAX_XML_DEPTH`](hcsp_core::input::MAX_XML_DEPTH), an element left
//! unclosed, content after the root element, and a `<geometry>` without a
//! shape.

use hcsp_core::input::MAX_XML_DEPTH;
use quick_xml::events::{BytesStart, Event};

/// The 1-based line of byte offset `pos` in `text`.
fn line_of(text: &str, pos: u64) -> usize {
    let end = usize::try_from(pos).unwrap_or(usize::MAX).min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

fn name_of(e: &BytesStart<'_>) -> String {
    String::from_utf8_lossy(e.name().as_ref()).into_owned()
}

fn attribute(e: &BytesStart<'_>, key: &str) -> Option<String> {
    let a = e.try_get_attribute(key).ok()??;
    a.unescape_value().ok().map(|v| v.into_owned())
}

/// An element being read: its name, the line it opened on, and for a
/// `<geometry>` whether a shape element was seen in it.
struct Open {
    name: String,
    line: usize,
    has_child: bool,
}

/// Checks the document's structure; `Err` is the message, with a line.
pub(crate) fn prescan(text: &str) -> Result<(), String> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut stack: Vec<Open> = Vec::new();
    let mut link: Option<String> = None;
    let mut root_closed = false;
    loop {
        let pos = reader.buffer_position();
        let event = reader
            .read_event()
            .map_err(|e| format!("line {}: {e}", line_of(text, reader.error_position())))?;
        let line = || line_of(text, pos);
        let trailing = |what: &str| {
            format!(
                "line {}: {what} after the end of the root element (only comments may follow it)",
                line_of(text, pos)
            )
        };
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                if root_closed {
                    return Err(trailing(&format!("element <{}>", name_of(e))));
                }
                if stack.len() >= MAX_XML_DEPTH {
                    return Err(format!(
                        "line {}: elements nested deeper than {MAX_XML_DEPTH} levels (a URDF needs 5)",
                        line()
                    ));
                }
                if let Some(parent) = stack.last_mut() {
                    parent.has_child = true;
                }
                let name = name_of(e);
                if name == "link" {
                    link = attribute(e, "name");
                }
                let empty = matches!(event, Event::Empty(_));
                if name == "geometry" && empty {
                    return Err(empty_geometry(link.as_deref(), line()));
                }
                if empty && stack.is_empty() {
                    root_closed = true;
                } else if !empty {
                    stack.push(Open {
                        name,
                        line: line(),
                        has_child: false,
                    });
                }
            }
            Event::End(_) => {
                if let Some(open) = stack.pop() {
                    if open.name == "geometry" && !open.has_child {
                        return Err(empty_geometry(link.as_deref(), open.line));
                    }
                    if stack.is_empty() {
                        root_closed = true;
                    }
                }
            }
            Event::Text(ref t) if root_closed && !t.iter().all(u8::is_ascii_whitespace) => {
                return Err(trailing("text"));
            }
            Event::CData(_) | Event::GeneralRef(_) if root_closed => {
                return Err(trailing("text"));
            }
            Event::Eof => {
                return match stack.first() {
                    Some(root) => Err(format!(
                        "the document ends before element <{}> opened on line {} is closed",
                        root.name, root.line
                    )),
                    None if !root_closed => Err("no root element".into()),
                    None => Ok(()),
                };
            }
            _ => {}
        }
    }
}

fn empty_geometry(link: Option<&str>, line: usize) -> String {
    let link = link.map_or_else(String::new, |l| format!("link {l:?}: "));
    format!(
        "line {line}: {link}<geometry> has no shape (it needs one <box>, <cylinder>, <sphere>, <capsule> or <mesh>)"
    )
}

#[cfg(test)]
mod tests {
    use super::prescan;

    #[test]
    fn accepts_a_plain_document() {
        assert_eq!(
            prescan(
                "<?xml version=\"1.0\"?>\n<robot name=\"r\"><link name=\"a\"><collision><geometry><box size=\"1 1 1\"/></geometry></collision></link></robot>\n<!-- done -->\n"
            ),
            Ok(())
        );
    }

    #[test]
    fn refuses_deep_nesting_without_recursing() {
        let deep = format!(
            "<robot>{}{}</robot>",
            "<a>".repeat(20_000),
            "</a>".repeat(20_000)
        );
        let e = prescan(&deep).expect_err("too deep");
        assert!(e.contains("nested deeper than"), "{e}");
    }

    #[test]
    fn names_the_line_of_an_unclosed_root_and_trailing_content() {
        let e = prescan("\n\n<robot name=\"r\">\n<link name=\"a\"/>\n").expect_err("unclosed");
        assert!(e.contains("<robot> opened on line 3 is closed"), "{e}");
        let e = prescan("<robot/>\n<robot/>").expect_err("two roots");
        assert!(
            e.starts_with("line 2: element <robot> after the end"),
            "{e}"
        );
        let e = prescan("<robot/>\ngarbage").expect_err("garbage");
        assert!(e.contains("text after the end"), "{e}");
    }

    #[test]
    fn names_the_link_of_an_empty_geometry() {
        let e =
            prescan("<robot>\n<link name=\"l1\"><collision><geometry/></collision></link></robot>")
                .expect_err("empty");
        assert!(
            e.starts_with("line 2: link \"l1\": <geometry> has no shape"),
            "{e}"
        );
        let e = prescan(
            "<robot><link name=\"l2\"><visual><geometry>\n</geometry></visual></link></robot>",
        )
        .expect_err("empty");
        assert!(e.contains("link \"l2\""), "{e}");
    }
}
