//! Validates a JUnit XML report against `schemas/junit.xsd`, the JUnit schema that Jenkins
//! reads (the xUnit plugin's `junit-10.xsd`), offline and in pure Rust.
//!
//! Why a validator of our own: the pure-Rust XSD crate on crates.io, `xmlschema` 0.0.14 (with
//! `oxml`), gets this schema wrong: it reads the repeated `xs:choice` of `<testcase>` as a
//! sequence (it demands one of each child, so it rejects every real report), ignores
//! `mixed="true"` (it rejects `<failure>` with text) and lets undeclared attributes through.
//! The complete validators bind libxml2, a C library.
//!
//! So this is a small validator for exactly the XSD 1.0 constructs that junit.xsd uses, its
//! rules read from the schema file, not written here: global elements; named and anonymous
//! complex types with `mixed`, `xs:sequence` and `xs:choice` (nested, with `minOccurs` and
//! `maxOccurs`), element references and local elements, attributes with `use="required"`;
//! `xs:string` and simple types restricted by `xs:pattern`. Any other construct in the schema
//! is an error, so that a changed schema cannot be checked only in part.

use std::collections::{BTreeSet, HashMap};
use std::path::Path;

use regex::Regex;
use roxmltree::{Document, Node};

const XS: &str = "http://www.w3.org/2001/XMLSchema";
const XSI: &str = "http://www.w3.org/2001/XMLSchema-instance";

/// Validates `xml` against the repository's `schemas/junit.xsd`; the error lists every
/// violation, one a line, each with its line number and element path.
///
/// Note that junit.xsd accepts any of its global elements as the root (`<testsuites>`,
/// `<testsuite>`, even `<failure>`): a caller that wants `<testsuites>` checks that itself.
pub fn validate_junit(xml: &str) -> Result<(), String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../schemas/junit.xsd");
    let xsd = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    validate(&xsd, xml).map_err(|e| format!("not valid against {}: {e}", path.display()))
}

/// Validates `xml` against the schema text `xsd` (which must keep to the constructs listed in
/// the module's documentation).
pub fn validate(xsd: &str, xml: &str) -> Result<(), String> {
    let schema = Schema::parse(xsd).map_err(|e| format!("the schema: {e}"))?;
    let doc = Document::parse(xml).map_err(|e| format!("not well-formed XML: {e}"))?;
    let mut errors = Vec::new();
    let root = doc.root_element();
    let name = root.tag_name().name();
    match schema.elements.get(name) {
        Some(decl) => schema.element(root, decl, &format!("/{name}"), &mut errors),
        None => {
            let mut names: Vec<&str> = schema.elements.keys().map(String::as_str).collect();
            names.sort_unstable();
            errors.push(format!(
                "line {}: the root <{name}> is not an element of the schema (it has: {})",
                line(root),
                names.join(", ")
            ));
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} violation(s):\n{}",
            errors.len(),
            errors.join("\n")
        ))
    }
}

/// The schema: its global elements by name.
struct Schema {
    elements: HashMap<String, ElementDecl>,
}

#[derive(Clone)]
struct ElementDecl {
    name: String,
    ty: Type,
}

#[derive(Clone)]
enum Type {
    Simple(SimpleType),
    Complex(ComplexType),
}

/// A string type; each step of restriction adds a list of patterns, of which the value must
/// match at least one (XSD ORs the patterns of one step and ANDs the steps).
#[derive(Clone)]
struct SimpleType {
    name: String,
    steps: Vec<Vec<(String, Regex)>>,
}

#[derive(Clone)]
struct ComplexType {
    mixed: bool,
    attributes: Vec<AttributeDecl>,
    content: Option<Particle>,
}

#[derive(Clone)]
struct AttributeDecl {
    name: String,
    ty: SimpleType,
    required: bool,
}

/// A term with its `minOccurs` and `maxOccurs` (`None`: unbounded).
#[derive(Clone)]
struct Particle {
    term: Term,
    min: u32,
    max: Option<u32>,
}

#[derive(Clone)]
enum Term {
    /// `<xs:element ref="name"/>`: the global element of that name.
    Ref(String),
    /// A local element declaration.
    Local(Box<ElementDecl>),
    Sequence(Vec<Particle>),
    Choice(Vec<Particle>),
}

/// The line of `node` in its document.
fn line(node: Node) -> u32 {
    node.document().text_pos_at(node.range().start).row
}

fn unsupported(node: Node, what: &str) -> String {
    format!(
        "line {}: {what} is not supported by this validator",
        line(node)
    )
}

/// The `xs:` element children of a schema node, without annotations.
fn xs_children<'a, 'i>(node: Node<'a, 'i>) -> Result<Vec<Node<'a, 'i>>, String> {
    let mut out = Vec::new();
    for child in node.children().filter(Node::is_element) {
        if child.tag_name().namespace() != Some(XS) {
            return Err(unsupported(
                child,
                &format!("<{}>", child.tag_name().name()),
            ));
        }
        if child.tag_name().name() != "annotation" {
            out.push(child);
        }
    }
    Ok(out)
}

/// Fails on an attribute of a schema node that is not in `allowed`.
fn only_attributes(node: Node, allowed: &[&str]) -> Result<(), String> {
    for a in node.attributes() {
        if a.namespace().is_some() || !allowed.contains(&a.name()) {
            let what = format!("attribute `{}` on xs:{}", a.name(), node.tag_name().name());
            return Err(unsupported(node, &what));
        }
    }
    Ok(())
}

fn required<'a>(node: Node<'a, '_>, name: &str) -> Result<&'a str, String> {
    node.attribute(name).ok_or_else(|| {
        let element = node.tag_name().name();
        format!("line {}: xs:{element} without `{name}`", line(node))
    })
}

/// Reads a schema document into [`Schema`].
struct Reader<'a, 'i> {
    root: Node<'a, 'i>,
}

impl Schema {
    fn parse(xsd: &str) -> Result<Schema, String> {
        let doc = Document::parse(xsd).map_err(|e| format!("not well-formed XML: {e}"))?;
        let root = doc.root_element();
        if root.tag_name().namespace() != Some(XS) || root.tag_name().name() != "schema" {
            return Err("the root is not xs:schema".into());
        }
        // No targetNamespace: the report's elements are in no namespace.
        only_attributes(root, &[])?;
        let reader = Reader { root };
        let mut elements = HashMap::new();
        for child in xs_children(root)? {
            match child.tag_name().name() {
                "element" => {
                    only_attributes(child, &["name", "type"])?;
                    let decl = reader.element(child)?;
                    elements.insert(decl.name.clone(), decl);
                }
                // Read where used; read here too so that an unused one is checked as well.
                "simpleType" | "complexType" => {
                    reader.definition(child)?;
                }
                other => return Err(unsupported(child, &format!("xs:{other}"))),
            }
        }
        let schema = Schema { elements };
        for decl in schema.elements.values() {
            if let Type::Complex(ComplexType {
                content: Some(p), ..
            }) = &decl.ty
            {
                schema.check_refs(p)?;
            }
        }
        Ok(schema)
    }

    /// Fails on a reference to an element the schema does not declare.
    fn check_refs(&self, particle: &Particle) -> Result<(), String> {
        match &particle.term {
            Term::Ref(name) if !self.elements.contains_key(name) => {
                Err(format!("a reference to the undeclared element `{name}`"))
            }
            Term::Ref(_) => Ok(()),
            Term::Local(decl) => match &decl.ty {
                Type::Complex(ComplexType {
                    content: Some(p), ..
                }) => self.check_refs(p),
                _ => Ok(()),
            },
            Term::Sequence(items) | Term::Choice(items) => {
                items.iter().try_for_each(|p| self.check_refs(p))
            }
        }
    }
}

impl<'a, 'i> Reader<'a, 'i> {
    /// An element declaration's name and type (`type="..."` or an anonymous type inside).
    fn element(&self, node: Node<'a, 'i>) -> Result<ElementDecl, String> {
        let name = required(node, "name")?.to_string();
        let children = xs_children(node)?;
        let ty = match (node.attribute("type"), children.as_slice()) {
            (Some(ty), []) => self.named_type(node, ty)?,
            (None, [inner]) if inner.tag_name().name() == "complexType" => {
                only_attributes(*inner, &["mixed"])?;
                Type::Complex(self.complex_type(*inner)?)
            }
            (None, [inner]) if inner.tag_name().name() == "simpleType" => {
                only_attributes(*inner, &[])?;
                Type::Simple(self.simple_type(*inner, &name)?)
            }
            _ => return Err(unsupported(node, "this form of xs:element")),
        };
        Ok(ElementDecl { name, ty })
    }

    /// The type a `type` or `base` attribute of `node` names: `xs:string`, or a type of the
    /// schema by its name.
    fn named_type(&self, node: Node<'a, 'i>, qname: &str) -> Result<Type, String> {
        let (prefix, local) = match qname.split_once(':') {
            Some((p, l)) => (Some(p), l),
            None => (None, qname),
        };
        match node.lookup_namespace_uri(prefix) {
            Some(XS) if local == "string" => Ok(Type::Simple(SimpleType {
                name: qname.to_string(),
                steps: Vec::new(),
            })),
            Some(XS) => Err(unsupported(node, &format!("the built-in type {qname}"))),
            Some(ns) => Err(format!("line {}: a type in namespace {ns}", line(node))),
            None => {
                let def = xs_children(self.root)?
                    .into_iter()
                    .find(|d| {
                        d.attribute("name") == Some(local) && d.tag_name().name() != "element"
                    })
                    .ok_or_else(|| format!("line {}: no type named `{qname}`", line(node)))?;
                self.definition(def)
            }
        }
    }

    /// A top-level `xs:simpleType` or `xs:complexType`.
    fn definition(&self, def: Node<'a, 'i>) -> Result<Type, String> {
        let name = required(def, "name")?;
        match def.tag_name().name() {
            "simpleType" => {
                only_attributes(def, &["name"])?;
                Ok(Type::Simple(self.simple_type(def, name)?))
            }
            "complexType" => {
                only_attributes(def, &["name", "mixed"])?;
                Ok(Type::Complex(self.complex_type(def)?))
            }
            other => Err(unsupported(def, &format!("xs:{other}"))),
        }
    }

    /// A simple type: an `xs:restriction` with `xs:pattern` facets.
    fn simple_type(&self, node: Node<'a, 'i>, name: &str) -> Result<SimpleType, String> {
        let [restriction] = xs_children(node)?[..] else {
            return Err(unsupported(
                node,
                "an xs:simpleType other than one xs:restriction",
            ));
        };
        if restriction.tag_name().name() != "restriction" {
            return Err(unsupported(
                restriction,
                "an xs:simpleType other than xs:restriction",
            ));
        }
        only_attributes(restriction, &["base"])?;
        let mut steps = match self.named_type(restriction, required(restriction, "base")?)? {
            Type::Simple(base) => base.steps,
            Type::Complex(_) => return Err(unsupported(restriction, "a complex base type")),
        };
        let mut patterns = Vec::new();
        for facet in xs_children(restriction)? {
            if facet.tag_name().name() != "pattern" {
                let what = format!("the facet xs:{}", facet.tag_name().name());
                return Err(unsupported(facet, &what));
            }
            only_attributes(facet, &["value"])?;
            let source = required(facet, "value")?;
            let regex = xsd_regex(source).map_err(|e| format!("line {}: {e}", line(facet)))?;
            patterns.push((source.to_string(), regex));
        }
        if !patterns.is_empty() {
            steps.push(patterns);
        }
        Ok(SimpleType {
            name: name.to_string(),
            steps,
        })
    }

    /// A complex type: `mixed`, at most one model group, then attributes.
    fn complex_type(&self, node: Node<'a, 'i>) -> Result<ComplexType, String> {
        let mixed = match node.attribute("mixed") {
            None | Some("false" | "0") => false,
            Some("true" | "1") => true,
            Some(other) => return Err(format!("line {}: mixed=\"{other}\"", line(node))),
        };
        let mut content = None;
        let mut attributes = Vec::new();
        for child in xs_children(node)? {
            match child.tag_name().name() {
                "sequence" | "choice" if content.is_none() && attributes.is_empty() => {
                    content = Some(self.particle(child)?);
                }
                "attribute" => attributes.push(self.attribute(child)?),
                other => return Err(unsupported(child, &format!("xs:{other} here"))),
            }
        }
        Ok(ComplexType {
            mixed,
            attributes,
            content,
        })
    }

    fn attribute(&self, node: Node<'a, 'i>) -> Result<AttributeDecl, String> {
        only_attributes(node, &["name", "type", "use"])?;
        if !xs_children(node)?.is_empty() {
            return Err(unsupported(node, "an anonymous attribute type"));
        }
        let name = required(node, "name")?.to_string();
        let ty = match self.named_type(node, node.attribute("type").unwrap_or("xs:string"))? {
            Type::Simple(ty) => ty,
            Type::Complex(_) => {
                return Err(format!("line {}: a complex attribute type", line(node)))
            }
        };
        let required = match node.attribute("use") {
            None | Some("optional") => false,
            Some("required") => true,
            Some(other) => return Err(unsupported(node, &format!("use=\"{other}\""))),
        };
        Ok(AttributeDecl { name, ty, required })
    }

    /// A particle of a content model: an element (reference or local) or a model group.
    fn particle(&self, node: Node<'a, 'i>) -> Result<Particle, String> {
        let occurs = |name: &str, default: u32| -> Result<Option<u32>, String> {
            match node.attribute(name) {
                None => Ok(Some(default)),
                Some("unbounded") => Ok(None),
                // Each occurrence is a copy in the automaton below: keep counts small.
                Some(n) => match n.parse::<u32>() {
                    Ok(n) if n <= 100 => Ok(Some(n)),
                    _ => Err(unsupported(node, &format!("{name}=\"{n}\""))),
                },
            }
        };
        let min =
            occurs("minOccurs", 1)?.ok_or_else(|| unsupported(node, "unbounded minOccurs"))?;
        let max = occurs("maxOccurs", 1)?;
        let term = match node.tag_name().name() {
            "element" if node.has_attribute("ref") => {
                only_attributes(node, &["ref", "minOccurs", "maxOccurs"])?;
                if !xs_children(node)?.is_empty() {
                    return Err(unsupported(node, "xs:element with both ref and content"));
                }
                let qname = required(node, "ref")?;
                if qname.contains(':') {
                    return Err(unsupported(node, "a prefixed element reference"));
                }
                Term::Ref(qname.to_string())
            }
            "element" => {
                only_attributes(node, &["name", "type", "minOccurs", "maxOccurs"])?;
                Term::Local(Box::new(self.element(node)?))
            }
            group @ ("sequence" | "choice") => {
                only_attributes(node, &["minOccurs", "maxOccurs"])?;
                let items = xs_children(node)?
                    .into_iter()
                    .map(|child| self.particle(child))
                    .collect::<Result<Vec<_>, _>>()?;
                if group == "sequence" {
                    Term::Sequence(items)
                } else {
                    Term::Choice(items)
                }
            }
            other => return Err(unsupported(node, &format!("xs:{other} in a content model"))),
        };
        Ok(Particle { term, min, max })
    }
}

/// An XSD regular expression as a Rust regex. XSD anchors the whole value, has no `^` and
/// `$` anchors (they are plain characters), and its `.` excludes `\r` as well as `\n`. The
/// escapes `\i` and `\c` and character class subtraction are not supported; an XSD construct
/// the `regex` crate does not know fails there.
fn xsd_regex(pattern: &str) -> Result<Regex, String> {
    let mut out = String::from(r"\A(?:");
    let mut in_class = false;
    let mut chars = pattern.chars();
    while let Some(c) = chars.next() {
        match c {
            '\\' => {
                let e = chars.next().ok_or("a pattern ending in a backslash")?;
                if "iIcC".contains(e) {
                    return Err(format!("the pattern escape \\{e} is not supported"));
                }
                out.push('\\');
                out.push(e);
            }
            '[' if in_class => return Err("character class subtraction is not supported".into()),
            '[' => {
                in_class = true;
                out.push('[');
                // A leading `^` negates, as in Rust; a `]` right after is not the end.
                let rest = chars.as_str();
                if let Some(after) = rest.strip_prefix('^') {
                    out.push('^');
                    chars = after.chars();
                }
            }
            ']' if in_class => {
                in_class = false;
                out.push(']');
            }
            // Class operators in Rust, plain characters in XSD.
            '&' | '~' if in_class => {
                out.push('\\');
                out.push(c);
            }
            '.' if !in_class => out.push_str(r"[^\n\r]"),
            '^' | '$' if !in_class => {
                out.push('\\');
                out.push(c);
            }
            _ => out.push(c),
        }
    }
    out.push_str(r")\z");
    Regex::new(&out).map_err(|e| format!("the pattern `{pattern}`: {e}"))
}

impl SimpleType {
    fn check(&self, value: &str) -> Result<(), String> {
        for step in &self.steps {
            if !step.iter().any(|(_, regex)| regex.is_match(value)) {
                let sources: Vec<&str> = step.iter().map(|(s, _)| s.as_str()).collect();
                return Err(format!(
                    "`{value}` is not a {}: it does not match the pattern `{}`",
                    self.name,
                    sources.join("` or `")
                ));
            }
        }
        Ok(())
    }
}

/// Whether `a` is one of the `xsi:` attributes that name a schema (allowed everywhere).
fn is_schema_location(a: &roxmltree::Attribute) -> bool {
    a.namespace() == Some(XSI) && matches!(a.name(), "schemaLocation" | "noNamespaceSchemaLocation")
}

impl Schema {
    /// Checks `node` against its declaration `decl`, adding each violation to `errors`.
    fn element(&self, node: Node, decl: &ElementDecl, path: &str, errors: &mut Vec<String>) {
        let at = |msg: String| format!("line {}: {path}: {msg}", line(node));
        if let Some(ns) = node.tag_name().namespace() {
            errors.push(at(format!(
                "in namespace {ns}; the schema's elements are in none"
            )));
            return;
        }
        let children: Vec<Node> = node.children().filter(Node::is_element).collect();
        let text = || {
            node.children()
                .filter(Node::is_text)
                .filter_map(|t| t.text())
        };
        let ct = match &decl.ty {
            Type::Simple(ty) => {
                for a in node.attributes().filter(|a| !is_schema_location(a)) {
                    errors.push(at(format!(
                        "attribute `{}` is not allowed (none is)",
                        a.name()
                    )));
                }
                for child in &children {
                    let name = child.tag_name().name();
                    errors.push(at(format!("<{name}> is not allowed: the content is text")));
                }
                if let Err(e) = ty.check(&text().collect::<String>()) {
                    errors.push(at(format!("the content {e}")));
                }
                return;
            }
            Type::Complex(ct) => ct,
        };
        for a in node.attributes().filter(|a| !is_schema_location(a)) {
            let declared = ct.attributes.iter().find(|d| d.name == a.name());
            match declared {
                Some(d) if a.namespace().is_none() => {
                    if let Err(e) = d.ty.check(a.value()) {
                        errors.push(at(format!("attribute `{}`: {e}", a.name())));
                    }
                }
                _ => {
                    let names: Vec<&str> = ct.attributes.iter().map(|d| d.name.as_str()).collect();
                    let msg = format!(
                        "attribute `{}` is not allowed (allowed: {})",
                        a.name(),
                        names.join(", ")
                    );
                    errors.push(at(msg));
                }
            }
        }
        for d in ct.attributes.iter().filter(|d| d.required) {
            if node.attribute(d.name.as_str()).is_none() {
                errors.push(at(format!(
                    "the required attribute `{}` is missing",
                    d.name
                )));
            }
        }
        if !ct.mixed {
            if let Some(t) = text().find(|t| !t.trim().is_empty()) {
                let msg = format!(
                    "text `{}` is not allowed (the content is elements only)",
                    t.trim()
                );
                errors.push(at(msg));
            }
        }
        let Some(model) = &ct.content else {
            for child in &children {
                let name = child.tag_name().name();
                errors.push(at(format!("<{name}> is not allowed: the element is empty")));
            }
            return;
        };
        let child_path = |child: &Node| {
            let name = child.tag_name().name();
            // prev_siblings starts at the child itself: the index counts from 1.
            let index = child
                .prev_siblings()
                .filter(|s| s.tag_name() == child.tag_name())
                .count();
            format!("{path}/{name}[{index}]")
        };
        let nfa = Nfa::new(model);
        let mut states = nfa.closure(BTreeSet::from([nfa.start]));
        for child in &children {
            let next = nfa.step(&states, child.tag_name().name());
            if next.is_empty() {
                // Reported, then passed over: the next child is checked as if it were absent.
                let name = child.tag_name().name();
                let msg = format!(
                    "<{name}> is not allowed here; expected {}",
                    nfa.expected(&states)
                );
                errors.push(format!(
                    "line {}: {}: {msg}",
                    line(*child),
                    child_path(child)
                ));
            } else {
                states = next;
            }
        }
        if !states.contains(&nfa.end) {
            errors.push(at(format!(
                "the content is incomplete; expected {}",
                nfa.expected(&states)
            )));
        }
        for child in &children {
            if let Some(decl) = self.declaration(model, child.tag_name().name()) {
                self.element(*child, decl, &child_path(child), errors);
            }
        }
    }

    /// The declaration that a content model gives to its child elements called `name`.
    fn declaration<'s>(&'s self, particle: &'s Particle, name: &str) -> Option<&'s ElementDecl> {
        match &particle.term {
            Term::Ref(r) if r == name => self.elements.get(r),
            Term::Local(decl) if decl.name == name => Some(decl),
            Term::Ref(_) | Term::Local(_) => None,
            Term::Sequence(items) | Term::Choice(items) => {
                items.iter().find_map(|p| self.declaration(p, name))
            }
        }
    }
}

/// A content model as a nondeterministic automaton over child element names (Thompson's
/// construction): a state has ε-moves and at most one move on an element name.
struct Nfa<'p> {
    states: Vec<State<'p>>,
    start: usize,
    end: usize,
}

#[derive(Default)]
struct State<'p> {
    eps: Vec<usize>,
    on: Option<(&'p str, usize)>,
}

impl<'p> Nfa<'p> {
    fn new(model: &'p Particle) -> Self {
        let mut nfa = Nfa {
            states: Vec::new(),
            start: 0,
            end: 0,
        };
        (nfa.start, nfa.end) = nfa.particle(model);
        nfa
    }

    fn state(&mut self) -> usize {
        self.states.push(State::default());
        self.states.len() - 1
    }

    /// The (entry, exit) states of `p` with its occurrence bounds.
    fn particle(&mut self, p: &'p Particle) -> (usize, usize) {
        let start = self.state();
        let mut end = start;
        for _ in 0..p.min {
            let (s, e) = self.term(&p.term);
            self.states[end].eps.push(s);
            end = e;
        }
        match p.max {
            // A loop: `end` is both the entry and the exit of any number of further copies.
            None => {
                let (s, e) = self.term(&p.term);
                self.states[end].eps.push(s);
                self.states[e].eps.push(end);
            }
            Some(max) => {
                for _ in p.min..max {
                    let (s, e) = self.term(&p.term);
                    let exit = self.state();
                    self.states[end].eps.extend([s, exit]);
                    self.states[e].eps.push(exit);
                    end = exit;
                }
            }
        }
        (start, end)
    }

    /// The (entry, exit) states of one occurrence of `term`.
    fn term(&mut self, term: &'p Term) -> (usize, usize) {
        match term {
            Term::Ref(name) => self.element(name),
            Term::Local(decl) => self.element(&decl.name),
            Term::Sequence(items) => {
                let start = self.state();
                let mut end = start;
                for item in items {
                    let (s, e) = self.particle(item);
                    self.states[end].eps.push(s);
                    end = e;
                }
                (start, end)
            }
            Term::Choice(items) => {
                let (start, end) = (self.state(), self.state());
                for item in items {
                    let (s, e) = self.particle(item);
                    self.states[start].eps.push(s);
                    self.states[e].eps.push(end);
                }
                (start, end)
            }
        }
    }

    fn element(&mut self, name: &'p str) -> (usize, usize) {
        let (s, e) = (self.state(), self.state());
        self.states[s].on = Some((name, e));
        (s, e)
    }

    /// `states` and every state reachable from them by ε-moves.
    fn closure(&self, mut states: BTreeSet<usize>) -> BTreeSet<usize> {
        let mut todo: Vec<usize> = states.iter().copied().collect();
        while let Some(s) = todo.pop() {
            for &next in &self.states[s].eps {
                if states.insert(next) {
                    todo.push(next);
                }
            }
        }
        states
    }

    /// The states after an element called `name` (empty: it is not allowed there).
    fn step(&self, states: &BTreeSet<usize>, name: &str) -> BTreeSet<usize> {
        let next = states
            .iter()
            .filter_map(|&s| {
                self.states[s]
                    .on
                    .filter(|(n, _)| *n == name)
                    .map(|(_, to)| to)
            })
            .collect();
        self.closure(next)
    }

    /// What may come in `states`, for messages.
    fn expected(&self, states: &BTreeSet<usize>) -> String {
        let mut names: Vec<String> = Vec::new();
        for &s in states {
            if let Some((name, _)) = self.states[s].on {
                let name = format!("<{name}>");
                if !names.contains(&name) {
                    names.push(name);
                }
            }
        }
        if states.contains(&self.end) {
            names.push("the end of the element".into());
        }
        if names.is_empty() {
            "nothing (no way on)".into()
        } else {
            names.join(", ")
        }
    }
}
