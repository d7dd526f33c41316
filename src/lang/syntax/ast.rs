//! The typed syntax tree: statements, fields, values and expressions, each with the
//! byte span it was written at.

/// A byte range in the source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Span {
    /// Length in bytes.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// Whether the span is empty.
    pub fn is_empty(&self) -> bool {
        self.end == self.start
    }
}

/// A name and where it was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    /// The name.
    pub name: String,
    /// Where.
    pub span: Span,
}

/// Binary operators of quantity expressions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// A quantity expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number with an optional unit.
    Quantity {
        /// The number as written.
        value: f64,
        /// The unit text and its span.
        unit: Option<(String, Span)>,
        /// Whole quantity.
        span: Span,
    },
    /// A reference to a `let` binding, a station, a keyword value...
    Name(Ident),
    /// A string literal.
    Str(String, Span),
    /// Negation.
    Neg(Box<Expr>, Span),
    /// A binary operation.
    Bin {
        /// Operator.
        op: BinOp,
        /// Left operand.
        lhs: Box<Expr>,
        /// Right operand.
        rhs: Box<Expr>,
        /// Whole expression.
        span: Span,
    },
}

impl Expr {
    /// Where the expression was written.
    pub fn span(&self) -> Span {
        match self {
            Expr::Quantity { span, .. }
            | Expr::Str(_, span)
            | Expr::Neg(_, span)
            | Expr::Bin { span, .. } => *span,
            Expr::Name(i) => i.span,
        }
    }
}

/// A field or setting value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A single expression.
    Expr(Expr),
    /// `[a, b, c]`.
    List(Vec<Expr>, Span),
    /// `{ name: value, ... }`.
    Block(Vec<BlockField>, Span),
    /// An epoch, `2031-03-20T12:00:00 UTC`.
    Epoch(Box<EpochAst>),
}

/// An epoch as written: its calendar fields, checked (and given a time scale) by the
/// checker.
#[derive(Debug, Clone, PartialEq)]
pub struct EpochAst {
    /// `YYYY-MM-DD`.
    pub date: String,
    /// `hh:mm[:ss[.fff]]`, if written.
    pub clock: Option<String>,
    /// The time scale's word and where it stands, if written.
    pub scale: Option<Ident>,
    /// The whole epoch.
    pub span: Span,
}

impl Value {
    /// Where the value was written.
    pub fn span(&self) -> Span {
        match self {
            Value::Expr(e) => e.span(),
            Value::List(_, s) | Value::Block(_, s) => *s,
            Value::Epoch(e) => e.span,
        }
    }
}

/// `name: value` in a block.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockField {
    /// BlockField name.
    pub name: Ident,
    /// Its value.
    pub value: Value,
}

/// A wait or a tof in an `eject` statement.
#[derive(Debug, Clone, PartialEq)]
pub enum TimingAst {
    /// `hohmann`.
    Hohmann(Span),
    /// A given time.
    Expr(Expr),
    /// `at EPOCH`: an absolute time (a wait only).
    At(Box<EpochAst>),
}

/// When a catch or toss at a tether's tip happens.
#[derive(Debug, Clone, PartialEq)]
pub enum TipTimeAst {
    /// `perigee [N]`: the N-th passage (1 when not written), and its span.
    Perigee(Option<Expr>, Span),
    /// A time after the mission's start.
    Expr(Expr),
    /// An epoch.
    At(Box<EpochAst>),
}

/// Where on the swing: `top`, `bottom`, or `phase ANGLE`.
#[derive(Debug, Clone, PartialEq)]
pub enum PhaseAst {
    /// `top` or `bottom` (the word, with its span).
    Word(Ident),
    /// An angle.
    Angle(Expr),
}

/// `at WHEN [PHASE]` of a catch or toss at a tip.
#[derive(Debug, Clone, PartialEq)]
pub struct TipWhenAst {
    /// When.
    pub time: TipTimeAst,
    /// Where on the swing, if written.
    pub phase: Option<PhaseAst>,
    /// The whole clause.
    pub span: Span,
}

/// What a `use` names.
#[derive(Debug, Clone, PartialEq)]
pub enum UseTarget {
    /// `use std/NAME`.
    Std(String),
    /// `use "path.relay"`.
    Path(String),
}

/// One statement.
#[derive(Debug, Clone, PartialEq)]
pub enum Stmt {
    /// `use ...`
    Use(UseTarget),
    /// `let NAME = EXPR`
    Let(Ident, Expr),
    /// `set NAME VALUE`
    Set(Ident, Value, Vec<Value>),
    /// `station NAME { ... }`
    Station(Ident, Vec<BlockField>),
    /// `network PREFIX { ... }`
    Network(Ident, Vec<BlockField>),
    /// `payload NAME { ... }`
    Payload(Ident, Vec<BlockField>),
    /// `eject ...`
    Eject {
        /// The payload.
        payload: Ident,
        /// `from STATION`, if written.
        from: Option<Ident>,
        /// The target station.
        to: Ident,
        /// The wait (None: not written).
        after: Option<TimingAst>,
        /// The time of flight (None: not written).
        tof: Option<TimingAst>,
        /// `revs`, `branch`, `arc` options.
        options: Vec<BlockField>,
    },
    /// `eject P [from T] at ...`: a toss from a tether's tip.
    Toss {
        /// The payload.
        payload: Ident,
        /// `from STATION`, if written.
        from: Option<Ident>,
        /// When and at which phase.
        when: TipWhenAst,
    },
    /// `catch P with T at ...`: a free payload caught at a tether's tip.
    Catch {
        /// The payload.
        payload: Ident,
        /// The tether station.
        station: Ident,
        /// When and at which phase.
        when: TipWhenAst,
    },
    /// `traffic MODE { ... }`
    Traffic(Ident, Vec<BlockField>),
    /// `maintain { ... }`
    Maintain(Vec<BlockField>, Span),
    /// `dispersion { ... }`
    Dispersion(Vec<BlockField>, Span),
    /// `correct { ... }`
    Correct(Vec<BlockField>, Span),
    /// `navigation { position: 0.5 m, velocity: 0.5 mm/s }`
    Navigation(Vec<BlockField>, Span),
    /// `limit WHAT EXPR`
    Limit(Ident, Expr),
    /// `expect WORDS OP VALUE [within TOLERANCE]`.
    Expect(ExpectAst),
    /// `simulate`
    Simulate,
    /// `report A, B`
    Report(Vec<Ident>),
    /// `optimize OBJECTIVE[, time] { ... }`: the objectives and the fields.
    Optimize(Vec<Ident>, Vec<BlockField>),
}

/// A statement and where it was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Statement {
    /// The statement.
    pub stmt: Stmt,
    /// Where.
    pub span: Span,
}

/// A comparison of an `expect`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compare {
    /// `<`
    Less,
    /// `<=`
    AtMost,
    /// `>`
    Greater,
    /// `>=`
    AtLeast,
    /// `=` (with `within`)
    Equal,
}

impl Compare {
    /// As written.
    pub fn symbol(self) -> &'static str {
        match self {
            Compare::Less => "<",
            Compare::AtMost => "<=",
            Compare::Greater => ">",
            Compare::AtLeast => ">=",
            Compare::Equal => "=",
        }
    }
}

/// `expect WORDS OP VALUE [within TOLERANCE]`: the words that name the quantity (names,
/// keywords and whole numbers, as written), the comparison, the value and its tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectAst {
    /// The words naming the quantity (`station`, `S1`, `a`).
    pub subject: Vec<Ident>,
    /// The comparison and where it was written.
    pub compare: (Compare, Span),
    /// The value compared with.
    pub value: Expr,
    /// `within TOLERANCE`.
    pub within: Option<Expr>,
}
