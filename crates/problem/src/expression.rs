//! The expression language: a lexer and a recursive-descent parser producing a syntax tree
//! with the column of every name and call (1-based, in characters).
//!
//! ```text
//! expr    := sum
//! sum     := product (('+' | '-') product)*
//! product := unary (('*' | '/') unary)*
//! unary   := ('-' | '+') unary | power
//! power   := primary ('^' unary)?          (right-associative: 2^3^2 = 2^9, -x^2 = -(x^2))
//! primary := number | name | name '(' expr (',' expr)* ')' | '(' expr ')'
//! ```

use std::fmt;

/// A binary operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryOp {
    /// `a + b`
    Add,
    /// `a - b`
    Sub,
    /// `a * b`
    Mul,
    /// `a / b`
    Div,
    /// `a ^ b`
    Pow,
}

/// A parsed expression. `column` is 1-based, counted in characters.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A numeric literal.
    Number(f64),
    /// A name (constant, state, control, definition, `t`, `tf`, `pi`).
    Name {
        /// The name.
        name: String,
        /// Its column.
        column: usize,
    },
    /// A function or table call.
    Call {
        /// The function or table name.
        name: String,
        /// The arguments.
        args: Vec<Expr>,
        /// The column of the name.
        column: usize,
    },
    /// Unary minus.
    Neg(Box<Expr>),
    /// A binary operation.
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
}

/// A syntax error with its column (1-based).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    /// Column of the offending character (1-based; one past the end for "unexpected end").
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&crate::error::with_column(&self.message, self.column))
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Number(f64),
    Name(String),
    Op(char),
    LParen,
    RParen,
    Comma,
    End,
}

fn describe(t: &Token) -> String {
    match t {
        Token::Number(v) => format!("number {v}"),
        Token::Name(n) => format!("name '{n}'"),
        Token::Op(c) => format!("'{c}'"),
        Token::LParen => "'('".into(),
        Token::RParen => "')'".into(),
        Token::Comma => "','".into(),
        Token::End => "end of expression".into(),
    }
}

fn lex(text: &str) -> Result<Vec<(Token, usize)>, ParseError> {
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let column = i + 1;
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let literal: String = chars[start..i].iter().collect();
            let value: f64 = literal.parse().map_err(|_| ParseError {
                column,
                message: format!("malformed number '{literal}'"),
            })?;
            tokens.push((Token::Number(value), column));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            tokens.push((Token::Name(chars[start..i].iter().collect()), column));
        } else {
            if c == '*' && chars.get(i + 1) == Some(&'*') {
                return Err(ParseError {
                    column,
                    message: "'**' is not an operator; write a power as x^2".into(),
                });
            }
            if matches!(c, '<' | '>' | '=' | '!') {
                return Err(ParseError {
                    column,
                    message: format!(
                        "unexpected character '{c}': an expression has no comparisons; write a constraint as its expression with \"lower\" and/or \"upper\" bounds (docs/problem-format.md)"
                    ),
                });
            }
            let token = match c {
                '+' | '-' | '*' | '/' | '^' => Token::Op(c),
                '(' => Token::LParen,
                ')' => Token::RParen,
                ',' => Token::Comma,
                _ => {
                    return Err(ParseError {
                        column,
                        message: format!(
                            "unexpected character '{c}'; operators are + - * / ^, names are letters, digits and _"
                        ),
                    })
                }
            };
            tokens.push((token, column));
            i += 1;
        }
    }
    tokens.push((Token::End, chars.len() + 1));
    Ok(tokens)
}

/// Deepest nesting of parentheses, calls, unary minus and powers accepted.
const MAX_DEPTH: usize = 200;

struct Parser {
    tokens: Vec<(Token, usize)>,
    pos: usize,
    depth: usize,
}

impl Parser {
    fn peek(&self) -> &Token {
        &self.tokens[self.pos].0
    }
    fn column(&self) -> usize {
        self.tokens[self.pos].1
    }
    fn next(&mut self) -> (Token, usize) {
        let t = self.tokens[self.pos].clone();
        if self.pos + 1 < self.tokens.len() {
            self.pos += 1;
        }
        t
    }
    fn error<T>(&self, expected: &str) -> Result<T, ParseError> {
        Err(ParseError {
            column: self.column(),
            message: format!("expected {expected}, found {}", describe(self.peek())),
        })
    }

    fn sum(&mut self) -> Result<Expr, ParseError> {
        let mut left = self.product()?;
        while let Token::Op(c @ ('+' | '-')) = *self.peek() {
            self.next();
            let right = self.product()?;
            let op = if c == '+' {
                BinaryOp::Add
            } else {
                BinaryOp::Sub
            };
            left = Expr::Binary(op, Box::new(left), Box::new(right));
        }
        Ok(left)
    }

    fn product(&mut self) -> Result<Expr, ParseError> {
        let mut left = self.unary()?;
        while let Token::Op(c @ ('*' | '/')) = *self.peek() {
            self.next();
            let right = self.unary()?;
            let op = if c == '*' {
                BinaryOp::Mul
            } else {
                BinaryOp::Div
            };
            left = Expr::Binary(op, Box::new(left), Box::new(right));
        }
        Ok(left)
    }

    fn unary(&mut self) -> Result<Expr, ParseError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(ParseError {
                column: self.column(),
                message: format!(
                    "expression nested deeper than {MAX_DEPTH} levels; use definitions to split it"
                ),
            });
        }
        let e = self.unary_inner();
        self.depth -= 1;
        e
    }

    fn unary_inner(&mut self) -> Result<Expr, ParseError> {
        match *self.peek() {
            Token::Op('-') => {
                self.next();
                Ok(Expr::Neg(Box::new(self.unary()?)))
            }
            Token::Op('+') => {
                self.next();
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Expr, ParseError> {
        let base = self.primary()?;
        if *self.peek() == Token::Op('^') {
            self.next();
            let exponent = self.unary()?;
            return Ok(Expr::Binary(
                BinaryOp::Pow,
                Box::new(base),
                Box::new(exponent),
            ));
        }
        Ok(base)
    }

    fn primary(&mut self) -> Result<Expr, ParseError> {
        match self.peek().clone() {
            Token::Number(v) => {
                self.next();
                Ok(Expr::Number(v))
            }
            Token::Name(name) => {
                let (_, column) = self.next();
                if *self.peek() != Token::LParen {
                    return Ok(Expr::Name { name, column });
                }
                self.next();
                let mut args = vec![self.sum()?];
                loop {
                    match self.peek() {
                        Token::Comma => {
                            self.next();
                            args.push(self.sum()?);
                        }
                        Token::RParen => {
                            self.next();
                            break;
                        }
                        _ => return self.error(&format!("',' or ')' in the call of '{name}'")),
                    }
                }
                Ok(Expr::Call { name, args, column })
            }
            Token::LParen => {
                self.next();
                let inner = self.sum()?;
                if *self.peek() != Token::RParen {
                    return self.error("')'");
                }
                self.next();
                Ok(inner)
            }
            _ => self.error("a number, a name or '('"),
        }
    }
}

/// True when `text` is one name of the expression language (a letter or `_`, then letters,
/// digits or `_`), so that an expression can refer to it.
pub fn is_identifier(text: &str) -> bool {
    let mut chars = text.chars();
    matches!(chars.next(), Some(c) if c.is_alphabetic() || c == '_')
        && chars.all(|c| c.is_alphanumeric() || c == '_')
}

/// Parses `text` into a syntax tree.
pub fn parse(text: &str) -> Result<Expr, ParseError> {
    let mut parser = Parser {
        tokens: lex(text)?,
        pos: 0,
        depth: 0,
    };
    if *parser.peek() == Token::End {
        return Err(ParseError {
            column: 1,
            message: "empty expression".into(),
        });
    }
    let expr = parser.sum()?;
    if *parser.peek() != Token::End {
        return parser.error("an operator or the end of the expression");
    }
    Ok(expr)
}

impl Expr {
    /// True when the tree calls `name` anywhere.
    pub fn calls(&self, name: &str) -> bool {
        match self {
            Expr::Number(_) | Expr::Name { .. } => false,
            Expr::Call { name: n, args, .. } => n == name || args.iter().any(|a| a.calls(name)),
            Expr::Neg(a) => a.calls(name),
            Expr::Binary(_, a, b) => a.calls(name) || b.calls(name),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precedence_and_associativity() {
        let e = parse("-x^2 + 2*3^2^0.5").unwrap();
        let Expr::Binary(BinaryOp::Add, l, r) = e else {
            panic!()
        };
        assert!(matches!(*l, Expr::Neg(_)));
        let Expr::Binary(BinaryOp::Mul, _, p) = *r else {
            panic!()
        };
        let Expr::Binary(BinaryOp::Pow, _, q) = *p else {
            panic!()
        };
        assert!(matches!(*q, Expr::Binary(BinaryOp::Pow, _, _)));
    }

    #[test]
    fn errors_name_the_column() {
        let e = parse("a + * b").unwrap_err();
        assert_eq!(e.column, 5);
        let e = parse("sin(x").unwrap_err();
        assert_eq!(e.column, 6);
        assert!(e.message.contains("')'"), "{e}");
        let e = parse("x # 2").unwrap_err();
        assert_eq!(e.column, 3);
        let e = parse("1.2.3").unwrap_err();
        assert_eq!(e.column, 1);
        assert!(parse("  ").is_err());
        let deep = format!("{}x{}", "(".repeat(5000), ")".repeat(5000));
        assert!(parse(&deep).unwrap_err().message.contains("nested deeper"));
        assert!(parse(&"-".repeat(5000)).is_err());
        assert_eq!(parse("1.5e-3").unwrap(), Expr::Number(1.5e-3));
        assert_eq!(parse(".5E2").unwrap(), Expr::Number(50.0));
    }
}
