//! Reading `trajectories.csv` back for `catswarm verify`.
//!
//! Minimal stand-in until the core's `verify::parse_csv` lands: it reads what
//! `catswarm_core::report::trajectories_csv` writes (and any file in the contract's shape, rows in
//! any order, RFC 4180 quoting), and refuses anything it cannot map onto the scenario.

use std::collections::HashMap;
use std::fmt;

use catswarm_core::verify::Trajectories;
use catswarm_core::{Point, Scenario};

/// Why a trajectories file cannot be used, with its 1-based line.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvError {
    pub line: usize,
    pub message: String,
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.line, self.message)
    }
}

fn err(line: usize, message: impl Into<String>) -> CsvError {
    CsvError {
        line,
        message: message.into(),
    }
}

/// Splits CSV text into records, each with the line it starts on.
fn records(text: &str) -> Result<Vec<(usize, Vec<String>)>, CsvError> {
    let mut out = Vec::new();
    let (mut line, mut start) = (1, 1);
    let mut fields = Vec::new();
    let mut field = String::new();
    let (mut quoted, mut in_quotes, mut blank) = (false, false, true);
    let mut it = text.chars().peekable();
    while let Some(c) = it.next() {
        if in_quotes {
            match c {
                '"' if it.peek() == Some(&'"') => {
                    it.next();
                    field.push('"');
                }
                '"' => in_quotes = false,
                '\n' => {
                    line += 1;
                    field.push(c);
                }
                _ => field.push(c),
            }
            continue;
        }
        match c {
            '"' if field.is_empty() && !quoted => {
                (quoted, in_quotes, blank) = (true, true, false);
            }
            ',' => {
                fields.push(std::mem::take(&mut field));
                (quoted, blank) = (false, false);
            }
            '\r' if it.peek() == Some(&'\n') => {}
            '\n' => {
                if !blank {
                    fields.push(std::mem::take(&mut field));
                    out.push((start, std::mem::take(&mut fields)));
                }
                line += 1;
                (start, quoted, blank) = (line, false, true);
            }
            _ if quoted => return Err(err(line, "text after a closing quote")),
            _ => {
                field.push(c);
                blank = false;
            }
        }
    }
    if in_quotes {
        return Err(err(start, "a quoted field is not closed"));
    }
    if !blank {
        fields.push(field);
        out.push((start, fields));
    }
    Ok(out)
}

#[derive(Clone, Copy)]
enum Agent {
    Robot(usize),
    Block(usize),
}

/// Parses `trajectories.csv` into positions per scenario robot and block, steps `0..=T`.
pub fn parse_trajectories(sc: &Scenario, text: &str) -> Result<Trajectories, CsvError> {
    let mut recs = records(text)?.into_iter();
    let (hline, header) = recs.next().ok_or_else(|| err(1, "the file is empty"))?;
    let col = |name: &str| {
        header.iter().position(|h| h.trim() == name).ok_or_else(|| {
            err(
                hline,
                format!("the header lacks column `{name}` (want step,agent,kind,x,y,mode)"),
            )
        })
    };
    let (cs, ca, ck, cx, cy) = (
        col("step")?,
        col("agent")?,
        col("kind")?,
        col("x")?,
        col("y")?,
    );
    let mut agents = HashMap::new();
    for (i, r) in sc.robots.iter().enumerate() {
        agents.insert(r.name.as_str(), Agent::Robot(i));
    }
    for (i, m) in sc.moving.iter().enumerate() {
        agents.insert(m.name.as_str(), Agent::Block(i));
    }
    let mut robots: Vec<Vec<Option<Point>>> = vec![Vec::new(); sc.robots.len()];
    let mut blocks: Vec<Vec<Option<Point>>> = vec![Vec::new(); sc.moving.len()];
    for (line, f) in recs {
        if f.len() != header.len() {
            return Err(err(
                line,
                format!("{} fields, the header has {}", f.len(), header.len()),
            ));
        }
        let step: usize = f[cs]
            .trim()
            .parse()
            .map_err(|_| err(line, format!("step `{}` is not a whole number", f[cs])))?;
        let num = |k: usize, what: &str| -> Result<f64, CsvError> {
            f[k].trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(line, format!("{what} `{}` is not a finite number", f[k])))
        };
        let p = Point::new(num(cx, "x")?, num(cy, "y")?);
        let name = f[ca].as_str();
        let agent = *agents.get(name).ok_or_else(|| {
            err(
                line,
                format!("agent `{name}` is neither a robot nor a moving obstacle of the scenario"),
            )
        })?;
        let (slots, want) = match agent {
            Agent::Robot(i) => (&mut robots[i], "robot"),
            Agent::Block(i) => (&mut blocks[i], "obstacle"),
        };
        if f[ck].trim() != want {
            return Err(err(
                line,
                format!(
                    "agent `{name}` has kind `{}`, the scenario makes it `{want}`",
                    f[ck]
                ),
            ));
        }
        if step > 100_000_000 {
            return Err(err(line, format!("step {step} is implausibly large")));
        }
        if slots.len() <= step {
            slots.resize(step + 1, None);
        }
        if slots[step].replace(p).is_some() {
            return Err(err(
                line,
                format!("a second row for agent `{name}` at step {step}"),
            ));
        }
    }
    let steps = robots
        .iter()
        .chain(&blocks)
        .map(Vec::len)
        .max()
        .unwrap_or(0);
    if steps == 0 {
        return Err(err(hline, "the file has no rows"));
    }
    let last_line = text.lines().count().max(1);
    let complete = |v: Vec<Option<Point>>, name: &str| -> Result<Vec<Point>, CsvError> {
        let have = v.iter().flatten().count();
        if have != steps {
            return Err(err(
                last_line,
                format!(
                    "agent `{name}` has {have} rows, expected {steps} (steps 0 to {})",
                    steps - 1
                ),
            ));
        }
        Ok(v.into_iter().flatten().collect())
    };
    Ok(Trajectories {
        robots: robots
            .into_iter()
            .zip(&sc.robots)
            .map(|(v, r)| complete(v, &r.name))
            .collect::<Result<_, _>>()?,
        blocks: blocks
            .into_iter()
            .zip(&sc.moving)
            .map(|(v, m)| complete(v, &m.name))
            .collect::<Result<_, _>>()?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_and_crlf() {
        let r = records("a,b\r\n\"x,\"\"y\"\"\",2\n\n3,4").unwrap();
        assert_eq!(r[0], (1, vec!["a".to_string(), "b".into()]));
        assert_eq!(r[1], (2, vec!["x,\"y\"".to_string(), "2".into()]));
        assert_eq!(r[2], (4, vec!["3".to_string(), "4".into()]));
    }

    #[test]
    fn reads_back_what_the_writer_wrote() {
        let mut sc = Scenario::paper();
        sc.robots.truncate(2);
        let text = "step,agent,kind,x,y,mode\n\
            0,R1,robot,4,12.5,start\n0,R2,robot,6.1,12.5,start\n0,M1,obstacle,20,3,moving\n0,M2,obstacle,4,9.5,moving\n\
            1,R2,robot,6.6,12.5,path\n1,R1,robot,4.5,12.5,path\n1,M1,obstacle,20,4,moving\n1,M2,obstacle,5,9.5,moving\n";
        let t = parse_trajectories(&sc, text).unwrap();
        assert_eq!(
            t.robots[1],
            vec![Point::new(6.1, 12.5), Point::new(6.6, 12.5)]
        );
        assert_eq!(t.blocks[0][1], Point::new(20.0, 4.0));
    }

    #[test]
    fn refuses_missing_rows_unknown_agents_and_nan() {
        let mut sc = Scenario::paper();
        sc.robots.truncate(1);
        sc.moving.clear();
        let h = "step,agent,kind,x,y,mode\n";
        let e = parse_trajectories(
            &sc,
            &format!("{h}0,R1,robot,4,12.5,start\n2,R1,robot,4,12.5,wait\n"),
        )
        .unwrap_err();
        assert!(
            e.message.contains("R1") && e.message.contains("2 rows"),
            "{e}"
        );
        let e = parse_trajectories(&sc, &format!("{h}0,R9,robot,4,12.5,start\n")).unwrap_err();
        assert_eq!(e.line, 2);
        let e = parse_trajectories(&sc, &format!("{h}0,R1,robot,NaN,12.5,start\n")).unwrap_err();
        assert!(e.message.contains("finite"), "{e}");
        let e = parse_trajectories(&sc, "step,agent,x,y\n").unwrap_err();
        assert!(e.message.contains("kind"), "{e}");
    }
}
