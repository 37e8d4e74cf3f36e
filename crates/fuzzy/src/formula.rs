//! The formulas of `Function` terms (fuzzylite's infix syntax): numbers, variable names,
//! `+ - * / ^ %`, unary minus, parentheses, the constants `pi` and `e`, and the functions of
//! C's math library that fuzzylite offers (`sin`, `fabs`, `pow`, `atan2` ...). Every value is
//! a double, so `1/2` is 0.5.

use std::fmt;

/// A parsed formula. Variables are resolved to slots by [`Formula::bind`].
#[derive(Debug, Clone, PartialEq)]
pub struct Formula {
    text: String,
    root: Node,
}

#[derive(Debug, Clone, PartialEq)]
enum Node {
    Num(f64),
    Var(String, usize),
    Neg(Box<Node>),
    Bin(char, Box<Node>, Box<Node>),
    Call(&'static str, Vec<Node>),
}

const FUNCTIONS: &[(&str, usize)] = &[
    ("abs", 1),
    ("fabs", 1),
    ("acos", 1),
    ("asin", 1),
    ("atan", 1),
    ("ceil", 1),
    ("cos", 1),
    ("cosh", 1),
    ("exp", 1),
    ("floor", 1),
    ("log", 1),
    ("log10", 1),
    ("log1p", 1),
    ("expm1", 1),
    ("round", 1),
    ("sin", 1),
    ("sinh", 1),
    ("sqrt", 1),
    ("tan", 1),
    ("tanh", 1),
    ("acosh", 1),
    ("asinh", 1),
    ("atanh", 1),
    ("pow", 2),
    ("atan2", 2),
    ("fmod", 2),
    ("min", 2),
    ("max", 2),
];

struct Parser<'a> {
    s: &'a [u8],
    pos: usize,
    depth: usize,
}

/// Deepest nesting of parentheses, calls and unary signs a formula may have (the parser
/// recurses; a hostile file must not exhaust the stack).
const MAX_DEPTH: usize = 64;

impl Parser<'_> {
    fn skip(&mut self) {
        while self.pos < self.s.len() && self.s[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip();
        self.s.get(self.pos).copied()
    }

    fn eat(&mut self, c: u8) -> bool {
        if self.peek() == Some(c) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn err(&self, what: &str) -> String {
        format!("{what} at character {}", self.pos + 1)
    }

    // sum := product (('+' | '-') product)*
    fn sum(&mut self) -> Result<Node, String> {
        let mut a = self.product()?;
        while let Some(op @ (b'+' | b'-')) = self.peek() {
            self.pos += 1;
            a = Node::Bin(op as char, Box::new(a), Box::new(self.product()?));
        }
        Ok(a)
    }

    // product := unary (('*' | '/' | '%') unary)*
    fn product(&mut self) -> Result<Node, String> {
        let mut a = self.unary()?;
        while let Some(op @ (b'*' | b'/' | b'%')) = self.peek() {
            self.pos += 1;
            a = Node::Bin(op as char, Box::new(a), Box::new(self.unary()?));
        }
        Ok(a)
    }

    // unary := ('-' | '+') unary | power
    fn unary(&mut self) -> Result<Node, String> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.err(&format!("formula nested deeper than {MAX_DEPTH}")));
        }
        let r = self.unary_inner();
        self.depth -= 1;
        r
    }

    fn unary_inner(&mut self) -> Result<Node, String> {
        if self.eat(b'-') {
            return Ok(Node::Neg(Box::new(self.unary()?)));
        }
        if self.eat(b'+') {
            return self.unary();
        }
        self.power()
    }

    // power := atom ('^' unary)?   (right-associative, binds tighter than unary minus on
    // its left: -2^2 = -4)
    fn power(&mut self) -> Result<Node, String> {
        let a = self.atom()?;
        if self.eat(b'^') {
            return Ok(Node::Bin('^', Box::new(a), Box::new(self.unary()?)));
        }
        Ok(a)
    }

    fn atom(&mut self) -> Result<Node, String> {
        match self.peek() {
            Some(b'(') => {
                self.pos += 1;
                let e = self.sum()?;
                if !self.eat(b')') {
                    return Err(self.err("expected `)`"));
                }
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == b'.' => {
                let start = self.pos;
                while self.pos < self.s.len()
                    && (self.s[self.pos].is_ascii_digit() || self.s[self.pos] == b'.')
                {
                    self.pos += 1;
                }
                // An exponent: 1e-3, 2.5E+4.
                if self.pos < self.s.len() && matches!(self.s[self.pos], b'e' | b'E') {
                    let save = self.pos;
                    self.pos += 1;
                    if self.pos < self.s.len() && matches!(self.s[self.pos], b'+' | b'-') {
                        self.pos += 1;
                    }
                    if self.pos < self.s.len() && self.s[self.pos].is_ascii_digit() {
                        while self.pos < self.s.len() && self.s[self.pos].is_ascii_digit() {
                            self.pos += 1;
                        }
                    } else {
                        self.pos = save;
                    }
                }
                let t = std::str::from_utf8(&self.s[start..self.pos]).unwrap_or("");
                t.parse::<f64>()
                    .map(Node::Num)
                    .map_err(|_| format!("`{t}` is not a number"))
            }
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => {
                let start = self.pos;
                while self.pos < self.s.len()
                    && (self.s[self.pos].is_ascii_alphanumeric() || self.s[self.pos] == b'_')
                {
                    self.pos += 1;
                }
                let name = std::str::from_utf8(&self.s[start..self.pos]).unwrap_or("");
                if self.peek() == Some(b'(') {
                    let Some(&(f, arity)) = FUNCTIONS.iter().find(|(f, _)| *f == name) else {
                        return Err(format!("unknown function `{name}`"));
                    };
                    self.pos += 1;
                    let mut args = vec![self.sum()?];
                    while self.eat(b',') {
                        args.push(self.sum()?);
                    }
                    if !self.eat(b')') {
                        return Err(self.err("expected `)` after the arguments"));
                    }
                    if args.len() != arity {
                        return Err(format!(
                            "`{name}` takes {arity} argument{}, got {}",
                            if arity == 1 { "" } else { "s" },
                            args.len()
                        ));
                    }
                    return Ok(Node::Call(f, args));
                }
                Ok(match name {
                    "pi" => Node::Num(std::f64::consts::PI),
                    "e" => Node::Num(std::f64::consts::E),
                    _ => Node::Var(name.to_string(), usize::MAX),
                })
            }
            Some(c) => Err(self.err(&format!("unexpected `{}`", c as char))),
            None => Err(self.err("unexpected end of formula")),
        }
    }
}

impl Formula {
    /// Parses a formula.
    ///
    /// ```
    /// use fuzzypilot_fuzzy::formula::Formula;
    /// let mut f = Formula::parse("sin(x)/x + 2^-1").unwrap();
    /// f.bind(|name| (name == "x").then_some(0)).unwrap();
    /// assert!((f.eval(&[0.5]) - (0.5f64.sin() / 0.5 + 0.5)).abs() < 1e-15);
    /// assert_eq!(Formula::parse("1/2").unwrap().eval(&[]), 0.5);
    /// assert!(Formula::parse("sin(1, 2)").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Formula, String> {
        let mut p = Parser {
            s: text.as_bytes(),
            pos: 0,
            depth: 0,
        };
        let root = p.sum()?;
        if p.peek().is_some() {
            return Err(p.err("unexpected text after the formula"));
        }
        Ok(Formula {
            text: text.trim().to_string(),
            root,
        })
    }

    /// The formula as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Resolves every variable to a slot of the value slice [`Formula::eval`] takes; the
    /// error names the first unknown one.
    pub fn bind(&mut self, slot: impl Fn(&str) -> Option<usize>) -> Result<(), String> {
        fn walk(n: &mut Node, slot: &dyn Fn(&str) -> Option<usize>) -> Result<(), String> {
            match n {
                Node::Num(_) => Ok(()),
                Node::Var(name, k) => {
                    *k = slot(name).ok_or_else(|| format!("unknown variable `{name}`"))?;
                    Ok(())
                }
                Node::Neg(a) => walk(a, slot),
                Node::Bin(_, a, b) => {
                    walk(a, slot)?;
                    walk(b, slot)
                }
                Node::Call(_, args) => args.iter_mut().try_for_each(|a| walk(a, slot)),
            }
        }
        walk(&mut self.root, &slot)
    }

    /// Evaluates with the bound slots' values (an unbound variable is NaN).
    pub fn eval(&self, values: &[f64]) -> f64 {
        fn ev(n: &Node, v: &[f64]) -> f64 {
            match n {
                Node::Num(x) => *x,
                Node::Var(_, k) => v.get(*k).copied().unwrap_or(f64::NAN),
                Node::Neg(a) => -ev(a, v),
                Node::Bin(op, a, b) => {
                    let (a, b) = (ev(a, v), ev(b, v));
                    match op {
                        '+' => a + b,
                        '-' => a - b,
                        '*' => a * b,
                        '/' => a / b,
                        '%' => a % b,
                        _ => a.powf(b),
                    }
                }
                Node::Call(f, args) => {
                    let x = ev(&args[0], v);
                    let y = args.get(1).map_or(f64::NAN, |b| ev(b, v));
                    match *f {
                        "abs" | "fabs" => x.abs(),
                        "acos" => x.acos(),
                        "asin" => x.asin(),
                        "atan" => x.atan(),
                        "ceil" => x.ceil(),
                        "cos" => x.cos(),
                        "cosh" => x.cosh(),
                        "exp" => x.exp(),
                        "floor" => x.floor(),
                        "log" => x.ln(),
                        "log10" => x.log10(),
                        "log1p" => x.ln_1p(),
                        "expm1" => x.exp_m1(),
                        "round" => x.round(),
                        "sin" => x.sin(),
                        "sinh" => x.sinh(),
                        "sqrt" => x.sqrt(),
                        "tan" => x.tan(),
                        "tanh" => x.tanh(),
                        "acosh" => x.acosh(),
                        "asinh" => x.asinh(),
                        "atanh" => x.atanh(),
                        "pow" => x.powf(y),
                        "atan2" => x.atan2(y),
                        "fmod" => x % y,
                        "min" => x.min(y),
                        _ => x.max(y),
                    }
                }
            }
        }
        ev(&self.root, values)
    }

    /// The variable names, in order of appearance.
    pub fn variables(&self) -> Vec<String> {
        fn walk(n: &Node, out: &mut Vec<String>) {
            match n {
                Node::Var(name, _) if !out.contains(name) => out.push(name.clone()),
                Node::Neg(a) => walk(a, out),
                Node::Bin(_, a, b) => {
                    walk(a, out);
                    walk(b, out);
                }
                Node::Call(_, args) => args.iter().for_each(|a| walk(a, out)),
                _ => {}
            }
        }
        let mut out = Vec::new();
        walk(&self.root, &mut out);
        out
    }
}

// In JSON a formula is its text.
impl serde::Serialize for Formula {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.text)
    }
}

impl<'de> serde::Deserialize<'de> for Formula {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Formula, D::Error> {
        let text = String::deserialize(d)?;
        Formula::parse(&text).map_err(serde::de::Error::custom)
    }
}

impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(text: &str, vars: &[(&str, f64)]) -> f64 {
        let mut f = Formula::parse(text).unwrap();
        f.bind(|n| vars.iter().position(|(v, _)| *v == n)).unwrap();
        f.eval(&vars.iter().map(|v| v.1).collect::<Vec<_>>())
    }

    #[test]
    fn precedence_and_functions_by_hand() {
        assert_eq!(value("1 + 2 * 3", &[]), 7.0);
        assert_eq!(value("(1 + 2) * 3", &[]), 9.0);
        assert_eq!(value("2 ^ 3 ^ 2", &[]), 512.0);
        assert_eq!(value("-2 ^ 2", &[]), -4.0);
        assert_eq!(value("7 % 4 - 1 / 4", &[]), 2.75);
        assert_eq!(value("fabs(a - b)", &[("a", 1.0), ("b", 3.5)]), 2.5);
        assert_eq!(value("pow(2, 10) + atan2(0, 1)", &[]), 1024.0);
        assert_eq!(value("1.5e2 + 2E-1", &[]), 150.2);
        assert!((value("sin(pi / 2) * e", &[]) - std::f64::consts::E).abs() < 1e-15);
    }

    #[test]
    fn errors_name_the_problem() {
        assert_eq!(
            Formula::parse("sin(").unwrap_err(),
            "unexpected end of formula at character 5"
        );
        assert_eq!(
            Formula::parse("foo(1)").unwrap_err(),
            "unknown function `foo`"
        );
        assert_eq!(
            Formula::parse("pow(1)").unwrap_err(),
            "`pow` takes 2 arguments, got 1"
        );
        assert_eq!(
            Formula::parse("1 2").unwrap_err(),
            "unexpected text after the formula at character 3"
        );
        let mut f = Formula::parse("x + y").unwrap();
        assert_eq!(
            f.bind(|n| (n == "x").then_some(0)).unwrap_err(),
            "unknown variable `y`"
        );
        assert_eq!(f.variables(), ["x", "y"]);
        let deep = format!("{}1{}", "(".repeat(10_000), ")".repeat(10_000));
        assert!(
            Formula::parse(&deep)
                .unwrap_err()
                .contains("nested deeper than 64")
        );
        assert!(Formula::parse(&"-".repeat(100_000)).is_err());
    }
}
