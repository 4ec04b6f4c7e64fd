//! The BVH text parser: `HIERARCHY` blocks, then the `MOTION` lines.
//!
//! The hierarchy is read token by token (braces and keywords may share a
//! line), the motion line by line (one frame a line). Every error names the
//! 1-based line where the parser found it. The parser does not recurse (the
//! open blocks are a stack of its own), and the nesting depth, the joint
//! count and the declared frame count are bounded ([`MAX_BVH_DEPTH`],
//! [`MAX_BVH_JOINTS`], [`MAX_BVH_FRAMES`]), each with its own error.

use std::path::Path;

use glam::DVec3;

use super::bvh_data::{BvhJoint, Channel, Motion};
use crate::{BvhLimit, Error};

/// The deepest nesting of `ROOT`/`JOINT` blocks the parser accepts (the root
/// is depth 1). Human rigs with fingers and toes nest about 15 deep.
pub const MAX_BVH_DEPTH: usize = 256;

/// The most joints (`ROOT` and `JOINT` blocks) a BVH file may hold; the CMU
/// rigs have 31, Character Creator rigs with fingers about 100.
pub const MAX_BVH_JOINTS: usize = 1024;

/// The most frames a BVH file may declare (`Frames:`): over 2 hours at 120 fps.
pub const MAX_BVH_FRAMES: usize = 1_000_000;

/// Parses BVH text read from `path` (used in errors only).
pub(super) fn parse(text: &str, path: &Path) -> Result<Motion, Error> {
    let mut parser = Parser {
        path,
        lines: text.lines().enumerate(),
        tokens: Vec::new(),
        pos: 0,
        line_no: 0,
    };
    let (joints, channel_count) = parser.hierarchy()?;
    let (frame_count, frame_time, values) = parser.motion(channel_count)?;
    Ok(Motion {
        joints,
        channel_count,
        frame_count,
        frame_time,
        values,
    })
}

/// A token with its 1-based line number.
struct Token<'a> {
    text: &'a str,
    line: usize,
}

struct Parser<'a, 'p> {
    path: &'p Path,
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    tokens: Vec<Token<'a>>,
    pos: usize,
    /// The 1-based number of the last line read (0 before the first).
    line_no: usize,
}

impl<'a> Parser<'a, '_> {
    fn error(&self, line: usize, reason: impl Into<String>) -> Error {
        Error::Bvh {
            path: self.path.to_path_buf(),
            line,
            reason: reason.into(),
        }
    }

    fn limit(&self, line: usize, what: BvhLimit, limit: usize) -> Error {
        Error::BvhLimit {
            path: self.path.to_path_buf(),
            line,
            what,
            limit,
        }
    }

    /// The next line and its 1-based number; `None` at end of input.
    fn next_line(&mut self) -> Option<(usize, &'a str)> {
        let (i, text) = self.lines.next()?;
        self.line_no = i + 1;
        Some((i + 1, text))
    }

    /// The next token of the hierarchy, refilling from the next lines.
    fn next(&mut self) -> Result<Token<'a>, Error> {
        while self.pos >= self.tokens.len() {
            let Some((line, text)) = self.next_line() else {
                return Err(self.error(self.line_no + 1, "unexpected end of file in HIERARCHY"));
            };
            self.tokens.clear();
            self.pos = 0;
            self.tokens
                .extend(text.split_whitespace().map(|text| Token { text, line }));
        }
        let t = &self.tokens[self.pos];
        self.pos += 1;
        Ok(Token {
            text: t.text,
            line: t.line,
        })
    }

    fn expect(&mut self, word: &str) -> Result<Token<'a>, Error> {
        let t = self.next()?;
        if t.text.eq_ignore_ascii_case(word) {
            Ok(t)
        } else {
            Err(self.error(t.line, format!("expected {word:?}, found {:?}", t.text)))
        }
    }

    fn number(&mut self) -> Result<f64, Error> {
        let t = self.next()?;
        parse_number(t.text).ok_or_else(|| {
            self.error(
                t.line,
                format!("expected a finite number, found {:?}", t.text),
            )
        })
    }

    fn vec3(&mut self) -> Result<DVec3, Error> {
        Ok(DVec3::new(self.number()?, self.number()?, self.number()?))
    }

    /// `HIERARCHY` and every `ROOT` block, up to (and including) `MOTION`.
    fn hierarchy(&mut self) -> Result<(Vec<BvhJoint>, usize), Error> {
        self.expect("HIERARCHY")?;
        let mut joints = Vec::new();
        let mut channel_count = 0;
        loop {
            let t = self.next()?;
            if t.text.eq_ignore_ascii_case("ROOT") {
                self.joint_tree(&mut joints, &mut channel_count)?;
            } else if t.text.eq_ignore_ascii_case("MOTION") {
                if joints.is_empty() {
                    return Err(self.error(t.line, "no ROOT joint before MOTION"));
                }
                if self.pos < self.tokens.len() {
                    let extra = self.tokens[self.pos].text;
                    return Err(self.error(t.line, format!("unexpected {extra:?} after MOTION")));
                }
                return Ok((joints, channel_count));
            } else {
                return Err(self.error(
                    t.line,
                    format!("expected ROOT or MOTION, found {:?}", t.text),
                ));
            }
        }
    }

    /// One `ROOT` block after its keyword with every `JOINT` block nested in
    /// it. The open blocks are an explicit stack, not recursion, so the
    /// thread's stack does not bound the nesting; [`MAX_BVH_DEPTH`] does.
    fn joint_tree(
        &mut self,
        joints: &mut Vec<BvhJoint>,
        channel_count: &mut usize,
    ) -> Result<(), Error> {
        // (index of the joint, its name) for each block not yet closed
        let mut open = vec![self.joint_header(None, joints, channel_count)?];
        while let Some(&(index, name)) = open.last() {
            let t = self.next()?;
            if t.text == "}" {
                open.pop();
            } else if t.text.eq_ignore_ascii_case("JOINT") {
                if open.len() >= MAX_BVH_DEPTH {
                    return Err(self.limit(t.line, BvhLimit::Depth, MAX_BVH_DEPTH));
                }
                let child = self.joint_header(Some(index), joints, channel_count)?;
                open.push(child);
            } else if t.text.eq_ignore_ascii_case("End") {
                self.expect("Site")?;
                self.expect("{")?;
                self.expect("OFFSET")?;
                let end = self.vec3()?;
                self.expect("}")?;
                if joints[index].end_site.replace(end).is_some() {
                    return Err(self.error(t.line, "second End Site in one joint"));
                }
            } else {
                return Err(self.error(
                    t.line,
                    format!(
                        "expected JOINT, End Site or }} in joint {name:?}, found {:?}",
                        t.text
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The start of a `ROOT`/`JOINT` block after its keyword: name, `{`,
    /// `OFFSET` and `CHANNELS`. Pushes the joint; returns its index and name.
    fn joint_header(
        &mut self,
        parent: Option<usize>,
        joints: &mut Vec<BvhJoint>,
        channel_count: &mut usize,
    ) -> Result<(usize, &'a str), Error> {
        let name = self.next()?;
        if name.text == "{" {
            return Err(self.error(name.line, "joint without a name"));
        }
        if joints.len() >= MAX_BVH_JOINTS {
            return Err(self.limit(name.line, BvhLimit::Joints, MAX_BVH_JOINTS));
        }
        self.expect("{")?;
        self.expect("OFFSET")?;
        let offset = self.vec3()?;
        let ct = self.expect("CHANNELS")?;
        let count_token = self.next()?;
        let count: usize = count_token.text.parse().map_err(|_| {
            self.error(
                count_token.line,
                format!("bad channel count {:?}", count_token.text),
            )
        })?;
        if count > 6 {
            return Err(self.error(ct.line, format!("channel count {count} is more than 6")));
        }
        let mut channels = Vec::with_capacity(count);
        for _ in 0..count {
            let t = self.next()?;
            let channel = Channel::parse(t.text).ok_or_else(|| {
                self.error(
                    t.line,
                    format!(
                        "CHANNELS {count} lists {} channel names, then {:?} (not a channel name)",
                        channels.len(),
                        t.text
                    ),
                )
            })?;
            if channels.contains(&channel) {
                return Err(self.error(t.line, format!("channel {:?} listed twice", t.text)));
            }
            channels.push(channel);
        }
        let index = joints.len();
        joints.push(BvhJoint {
            name: name.text.to_owned(),
            parent,
            offset,
            channels,
            first_channel: *channel_count,
            end_site: None,
        });
        *channel_count += count;
        Ok((index, name.text))
    }

    /// `Frames:`, `Frame Time:` and the frame lines.
    fn motion(&mut self, channel_count: usize) -> Result<(usize, f64, Vec<f64>), Error> {
        let header = |parser: &mut Self, key: &str| -> Result<(usize, &'a str), Error> {
            loop {
                let Some((line, text)) = parser.next_line() else {
                    return Err(parser.error(parser.line_no + 1, format!("missing {key:?} line")));
                };
                let trimmed = text.trim();
                if trimmed.is_empty() {
                    continue;
                }
                let value = strip_prefix_ci(trimmed, key).ok_or_else(|| {
                    parser.error(line, format!("expected {key:?}, found {trimmed:?}"))
                })?;
                return Ok((line, value.trim()));
            }
        };
        let (line, text) = header(self, "Frames:")?;
        let frame_count: usize = text
            .parse()
            .map_err(|_| self.error(line, format!("bad frame count {text:?}")))?;
        if frame_count > MAX_BVH_FRAMES {
            return Err(self.limit(line, BvhLimit::Frames, MAX_BVH_FRAMES));
        }
        let (line, text) = header(self, "Frame Time:")?;
        let frame_time = parse_number(text).filter(|t| *t > 0.0).ok_or_else(|| {
            self.error(line, format!("bad frame time {text:?} (must be positive)"))
        })?;
        // reserved up to 8 MB: the declared count is not yet backed by lines
        let mut values = Vec::with_capacity(frame_count.saturating_mul(channel_count).min(1 << 20));
        let mut frames = 0;
        while frames < frame_count {
            let Some((line, text)) = self.next_line() else {
                return Err(self.error(
                    self.line_no + 1,
                    format!("file ends after {frames} of the {frame_count} frames declared"),
                ));
            };
            if text.trim().is_empty() {
                continue;
            }
            let before = values.len();
            for token in text.split_whitespace() {
                let v = parse_number(token).ok_or_else(|| {
                    self.error(line, format!("expected a finite number, found {token:?}"))
                })?;
                values.push(v);
            }
            let got = values.len() - before;
            if got != channel_count {
                return Err(self.error(
                    line,
                    format!("frame {frames} has {got} values, the hierarchy declares {channel_count} channels"),
                ));
            }
            frames += 1;
        }
        while let Some((line, text)) = self.next_line() {
            if !text.trim().is_empty() {
                return Err(self.error(
                    line,
                    format!("more frame lines than the {frame_count} frames declared"),
                ));
            }
        }
        Ok((frame_count, frame_time, values))
    }
}

/// A finite `f64`, or `None`.
fn parse_number(token: &str) -> Option<f64> {
    token.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// `text` without the prefix `key` (ASCII case-insensitive, inner spaces free).
fn strip_prefix_ci<'t>(text: &'t str, key: &str) -> Option<&'t str> {
    let mut rest = text;
    for word in key.split_whitespace() {
        rest = rest.trim_start();
        if !rest
            .get(..word.len())
            .is_some_and(|head| head.eq_ignore_ascii_case(word))
        {
            return None;
        }
        rest = &rest[word.len()..];
    }
    Some(rest)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::super::bvh_data::fixtures::TWO_BONES;
    use super::super::bvh_data::Motion;
    use super::{MAX_BVH_DEPTH, MAX_BVH_FRAMES, MAX_BVH_JOINTS};
    use crate::{BvhLimit, Error};

    /// The parser alone, as `Bvh::parse` calls it.
    fn parse(text: &str) -> Result<Motion, Error> {
        super::parse(text, Path::new("<memory>"))
    }

    fn line_of(e: &Error) -> usize {
        match e {
            Error::Bvh { line, .. } => *line,
            other => panic!("not a BVH error: {other}"),
        }
    }

    #[test]
    fn errors_carry_line_numbers() {
        // truncated: two frames declared, one given
        let truncated: String = TWO_BONES
            .lines()
            .take(19)
            .map(|l| format!("{l}\n"))
            .collect();
        let e = parse(&truncated).unwrap_err();
        assert_eq!(line_of(&e), 20, "{e}");
        assert!(e.to_string().contains("1 of the 2 frames"), "{e}");
        // bad channel count: 3 declared, 2 names
        let e = parse(&TWO_BONES.replace(
            "CHANNELS 3 Zrotation Yrotation Xrotation",
            "CHANNELS 3 Zrotation Yrotation",
        ))
        .unwrap_err();
        assert_eq!(line_of(&e), 10, "{e}");
        // non-numeric offset and value
        let e = parse(&TWO_BONES.replace("OFFSET 0 10 0", "OFFSET 0 ten 0")).unwrap_err();
        assert_eq!(line_of(&e), 8, "{e}");
        let e = parse(&TWO_BONES.replace("1 2 3 0 0 0", "1 2 x 0 0 0")).unwrap_err();
        assert_eq!(line_of(&e), 19, "{e}");
        // NaN is not a number here
        let e = parse(&TWO_BONES.replace("1 2 3 0 0 0", "1 2 NaN 0 0 0")).unwrap_err();
        assert_eq!(line_of(&e), 19, "{e}");
        // too few values on a frame line
        let e = parse(&TWO_BONES.replace("1 2 3 0 0 0 0 0 0", "1 2 3 0 0 0 0 0")).unwrap_err();
        assert_eq!(line_of(&e), 19, "{e}");
        // too many frame lines
        let e = parse(&format!("{TWO_BONES}0 0 0 0 0 0 0 0 0\n")).unwrap_err();
        assert_eq!(line_of(&e), 21, "{e}");
        // missing brace: the file ends inside the hierarchy
        let e = parse("HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 0\n").unwrap_err();
        assert_eq!(line_of(&e), 6, "{e}");
        // bad frame time, bad keyword, empty text
        assert_eq!(
            line_of(&parse(&TWO_BONES.replace("0.5", "-1")).unwrap_err()),
            18
        );
        assert_eq!(
            line_of(&parse(&TWO_BONES.replace("JOINT", "JOIN")).unwrap_err()),
            6
        );
        assert_eq!(line_of(&parse("").unwrap_err()), 1);
        assert_eq!(
            line_of(&parse(&TWO_BONES.replace("CHANNELS 3", "CHANNELS 9")).unwrap_err()),
            9
        );
    }

    /// A chain of `depth` joints, each nested in the one before, and
    /// `siblings` more joints side by side under the root; one channel, one
    /// frame.
    fn nested(depth: usize, siblings: usize) -> String {
        let mut text = String::from("HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n");
        for _ in 0..siblings {
            text.push_str("JOINT s\n{\nOFFSET 0 1 0\nCHANNELS 0\n}\n");
        }
        for _ in 1..depth {
            text.push_str("JOINT j\n{\nOFFSET 0 1 0\nCHANNELS 0\n");
        }
        text.push_str(&"}\n".repeat(depth));
        text.push_str("MOTION\nFrames: 1\nFrame Time: 0.1\n0\n");
        text
    }

    fn limit_of(e: &Error) -> (BvhLimit, usize) {
        match e {
            Error::BvhLimit { what, line, .. } => (*what, *line),
            other => panic!("not a BVH limit: {other}"),
        }
    }

    #[test]
    fn deep_nesting_is_a_typed_error_not_a_stack_overflow() {
        // 20,000 deep overflowed the recursive parser's stack (an abort)
        let e = parse(&nested(20_000, 0)).unwrap_err();
        // the first JOINT past the limit: the root takes 5 lines, each open
        // joint 4
        let line = 5 + 4 * (MAX_BVH_DEPTH - 1) + 1;
        assert_eq!(limit_of(&e), (BvhLimit::Depth, line), "{e}");
        assert!(e.to_string().contains("nesting depth"), "{e}");
        // the limit itself parses, with the parents in order
        let m = parse(&nested(MAX_BVH_DEPTH, 0)).unwrap();
        assert_eq!(m.joints.len(), MAX_BVH_DEPTH);
        assert!(m
            .joints
            .iter()
            .enumerate()
            .skip(1)
            .all(|(i, j)| j.parent == Some(i - 1)));
        assert_eq!(
            parse(&nested(MAX_BVH_DEPTH + 1, 0))
                .map_err(|e| limit_of(&e).0)
                .unwrap_err(),
            BvhLimit::Depth
        );
    }

    #[test]
    fn joint_and_frame_counts_are_bounded() {
        let m = parse(&nested(1, MAX_BVH_JOINTS - 1)).unwrap();
        assert_eq!(m.joints.len(), MAX_BVH_JOINTS);
        assert!(m.joints[1..].iter().all(|j| j.parent == Some(0)));
        let e = parse(&nested(1, MAX_BVH_JOINTS)).unwrap_err();
        // the name of the joint one past the limit: the root's 5 lines,
        // then 5 a sibling
        assert_eq!(
            limit_of(&e),
            (BvhLimit::Joints, 5 + 5 * (MAX_BVH_JOINTS - 1) + 1),
            "{e}"
        );
        // a declared frame count past the limit fails at its line, before
        // the frames are read
        let text = TWO_BONES.replace("Frames: 2", &format!("Frames: {}", MAX_BVH_FRAMES + 1));
        let e = parse(&text).unwrap_err();
        assert_eq!(limit_of(&e), (BvhLimit::Frames, 17), "{e}");
        let text = TWO_BONES.replace("Frames: 2", "Frames: 18446744073709551615");
        assert_eq!(limit_of(&parse(&text).unwrap_err()).0, BvhLimit::Frames);
    }
}
