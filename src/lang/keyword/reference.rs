//! The language reference of the user's book, written from the lexicon: every statement,
//! setting, clause, report, block field, keyword set, unit and diagnostic code with its
//! help text, in the order the keyword sets list them.

use super::*;
use crate::lang::code::Code;
use crate::lang::units::{UNITS, unit_help};
use std::fmt::Write;

/// Where the book keeps the reference, from the repository's root.
pub const REFERENCE_PATH: &str = "docs/src/reference/language.md";

/// A Markdown table cell: pipes escaped, on one line.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

/// A table of one keyword set: each word and what it means.
fn words_table<K: Keyword>(out: &mut String) {
    out.push_str("| word | meaning |\n|---|---|\n");
    for k in K::ALL {
        let _ = writeln!(out, "| `{}` | {} |", k.word(), cell(k.help()));
    }
    for (old, new) in K::RENAMED {
        let _ = writeln!(
            out,
            "| `{old}` | the old spelling of `{}`, still read with a `relay::renamed` warning |",
            new.word()
        );
    }
    out.push('\n');
}

/// One section of a keyword set, titled by what it is.
fn words_section<K: Keyword>(out: &mut String, title: &str) {
    let _ = writeln!(out, "### {title}\n");
    words_table::<K>(out);
}

/// The whole reference, as the book shows it.
pub fn language_reference() -> String {
    let mut out = String::new();
    out.push_str(
        "# Language reference\n\n\
         <!-- Written by relay from its lexicon (src/lang/keyword/): do not edit by hand. \
         `RELAY_BLESS=1 cargo test --release --test suite book::` rewrites it. -->\n\n\
         Every word relay reads, with the help its diagnostics, hovers and completions \
         give. The forms of each statement are shown as `WORD: form`; values are any unit \
         of the dimension named (see [Units](#units)).\n\n",
    );
    out.push_str("## Statements\n\n");
    words_table::<Statement>(&mut out);
    out.push_str("## Settings (`set NAME VALUE`)\n\n");
    words_table::<Setting>(&mut out);
    out.push_str("## Clauses of `eject` and `catch`\n\n");
    words_table::<Clause>(&mut out);
    out.push_str("## Reports (`report NAME, ...`)\n\n");
    words_table::<ReportKind>(&mut out);
    out.push_str("## Blocks and their fields\n\n");
    for block in BLOCKS {
        let _ = writeln!(out, "### `{block} {{ ... }}`\n");
        out.push_str("| field | meaning |\n|---|---|\n");
        for (b, field, help) in FIELD_HELP {
            if b == block {
                let _ = writeln!(out, "| `{field}` | {} |", cell(help));
            }
        }
        out.push('\n');
    }
    out.push_str("## Expectations (`expect QUANTITY COMPARISON VALUE`)\n\n");
    out.push_str("Comparisons are `<`, `<=`, `>`, `>=`, and `=` with `within TOLERANCE`.\n\n");
    words_section::<Measure>(&mut out, "Quantities");
    words_section::<CostKind>(&mut out, "Costs (`expect cost NAME`)");
    words_section::<OrbitValue>(&mut out, "Orbit elements (`expect station S ELEMENT`)");
    words_section::<EventValue>(&mut out, "Event values (`expect event P N VALUE`)");
    out.push_str("## Keyword sets\n\n");
    words_section::<ArcRule>(&mut out, "Arc rules (`set arc`, `arc`)");
    words_section::<Branch>(&mut out, "Branches (`branch`)");
    words_section::<VrelTof>(&mut out, "Which tof (`vrel_tof`)");
    words_section::<Method>(&mut out, "Optimizers (`method:`)");
    words_section::<Objective>(&mut out, "Objectives (`optimize NAME`)");
    words_section::<TrafficMode>(&mut out, "Traffic modes (`traffic NAME`)");
    words_section::<Spacing>(&mut out, "Network spacings (`spacing:`)");
    words_section::<MaintainWhen>(&mut out, "Restore triggers (`maintain { when: ... }`)");
    words_section::<BurnsWord>(&mut out, "Burn models (`maintain { burns: ... }`)");
    words_section::<ThrusterKind>(&mut out, "Thrusters (`thruster: { kind: ... }`)");
    words_section::<GravityWord>(&mut out, "Gravity models (`set gravity`)");
    words_section::<DragWord>(&mut out, "Atmospheres (`set drag`)");
    words_section::<ThirdBodyWord>(&mut out, "Third bodies (`set third_body`)");
    words_section::<Sense>(&mut out, "Tether spin senses (`sense:`)");
    words_section::<SwingPhase>(&mut out, "Swing phases (of a tip event)");
    words_section::<crate::engine::uncertainty::Aim>(&mut out, "Correction aims (`aim:`)");
    words_section::<crate::optimize::sweep::Vary>(
        &mut out,
        "Sweep variables (`relay sweep --vary`)",
    );
    out.push_str("## Units\n\n");
    out.push_str("A unit is a word, a power (`km^3`) or a quotient (`km/s`, `km^3/s^2`, `kg/m^3`); `%` is a share.\n\n");
    out.push_str("| unit | what it is |\n|---|---|\n");
    for unit in UNITS.iter().map(|u| u.0).chain(["%"]) {
        let help = unit_help(unit).unwrap_or_default();
        let _ = writeln!(out, "| `{unit}` | {} |", cell(&help));
    }
    out.push_str("\n## Diagnostic codes\n\n");
    out.push_str(
        "Every diagnostic names its code (`relay::unit`); a warning's code is the same word.\n\n",
    );
    out.push_str("| code | meaning |\n|---|---|\n");
    for code in Code::ALL {
        let _ = writeln!(out, "| `{}` | {} |", code.as_str(), cell(code.meaning()));
    }
    out
}
