use std::fmt;

/// Why a scenario cannot be used: which file, which field or robot, the line where there is one,
/// what is wrong and what to do. The CLI prints it and exits 2.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    pub file: String,
    pub line: Option<usize>,
    /// The field, robot or obstacle concerned, e.g. `robots[3] (R4).start`.
    pub field: String,
    pub problem: String,
    /// What the user can do about it.
    pub fix: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if !self.field.is_empty() {
            write!(f, ": {}", self.field)?;
        }
        write!(f, ": {}", self.problem)?;
        if !self.fix.is_empty() {
            write!(f, "; {}", self.fix)?;
        }
        Ok(())
    }
}

impl std::error::Error for InputError {}
