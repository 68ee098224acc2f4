//! A flat row-major 2-D array, indexed `y * width + x` (as `pathfinding::Matrix` does).

use std::fmt;

/// A `width` × `height` array of `T`, row-major.
#[derive(Clone, PartialEq)]
pub struct Grid<T> {
    pub width: usize,
    pub height: usize,
    pub data: Vec<T>,
}

impl<T: Clone> Grid<T> {
    /// A grid filled with `value`.
    ///
    /// # Example
    /// ```
    /// let g = catswarm_core::grid::Grid::new(3, 2, 0u8);
    /// assert_eq!(g.data.len(), 6);
    /// ```
    pub fn new(width: usize, height: usize, value: T) -> Self {
        Grid {
            width,
            height,
            data: vec![value; width * height],
        }
    }
}

impl<T> Grid<T> {
    /// Flat index of `(x, y)`.
    #[inline]
    pub fn index(&self, x: usize, y: usize) -> usize {
        y * self.width + x
    }

    /// `(x, y)` of a flat index.
    #[inline]
    pub fn coords(&self, i: usize) -> (usize, usize) {
        (i % self.width, i / self.width)
    }

    /// Whether signed `(x, y)` lies on the grid.
    #[inline]
    pub fn contains(&self, x: i64, y: i64) -> bool {
        x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height
    }

    #[inline]
    pub fn get(&self, x: usize, y: usize) -> &T {
        &self.data[y * self.width + x]
    }

    #[inline]
    pub fn set(&mut self, x: usize, y: usize, v: T) {
        let i = self.index(x, y);
        self.data[i] = v;
    }
}

/// ASCII art, row 0 on top as in a MovingAI map: `.` free, `@` blocked.
impl fmt::Debug for Grid<bool> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "Grid {}x{} (true = '@')", self.width, self.height)?;
        for y in 0..self.height {
            for x in 0..self.width {
                f.write_str(if *self.get(x, y) { "@" } else { "." })?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

impl fmt::Debug for Grid<f32> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "Grid<f32> {}x{}", self.width, self.height)?;
        for y in 0..self.height {
            for x in 0..self.width {
                write!(f, "{:7.2}", self.get(x, y))?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}
