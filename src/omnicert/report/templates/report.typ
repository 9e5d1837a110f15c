// omnicert stability report (PDF).  Every text comes from the JSON in sys.inputs.data and is
// shown as a string: user strings are data here, never markup.
#let data = json(bytes(sys.inputs.data))
#let c = data.content

#let ink = rgb("#1d1d1f")
#let muted = rgb("#5a5a60")
#let rule = rgb("#d5d5da")
#let soft = rgb("#f5f6f8")
#let tones = (
  certified: (rgb("#1e7b34"), rgb("#e8f4ea")),
  not_certified: (rgb("#8a5a00"), rgb("#fff4dc")),
  refuted: (rgb("#a3122a"), rgb("#fbe7ea")),
  internal_error: (rgb("#5b2a86"), rgb("#f1e9f8")),
)
#let tone = tones.at(c.verdict, default: (ink, soft))
#let status-colour(s) = if s == "certified" { tones.certified.at(0) } else if s == "refuted" {
  tones.refuted.at(0)
} else if s == "not_certified" { tones.not_certified.at(0) } else { muted }

#set document(title: c.title, author: "omnicert", date: none)
#set page(
  paper: "a4",
  margin: (x: 17mm, top: 17mm, bottom: 18mm),
  footer: context [
    #set text(7.5pt, fill: muted)
    #c.title
    #h(1fr)
    page #counter(page).display() of #counter(page).final().first()
  ],
)
#set text(font: "DejaVu Sans", size: 8.6pt, fill: ink, lang: "en", hyphenate: false)
#set par(justify: false, leading: 0.55em, spacing: 0.8em)
#show heading.where(level: 1): it => block(above: 1.1em, below: 0.6em, width: 100%, stroke: (bottom: 1pt + rule), inset: (bottom: 3pt))[#text(12pt, weight: "bold", it.body)]
#show heading.where(level: 2): it => block(above: 0.9em, below: 0.45em)[#text(9.5pt, weight: "bold", it.body)]
#set table(stroke: 0.5pt + rule, inset: (x: 4pt, y: 3pt))

#let mono(s) = text(font: "DejaVu Sans Mono", size: 7.6pt, s)
#let grid-table(t, columns: auto) = table(
  columns: if columns == auto { t.header.len() } else { columns },
  fill: (_, y) => if y == 0 { soft },
  table.header(..t.header.map(h => strong(h))),
  ..t.rows.flatten().map(x => [#x]),
)

// ---- header ---------------------------------------------------------------------------------
#text(7.5pt, fill: muted, tracking: 0.08em)[OMNICERT STABILITY REPORT]
#v(-0.4em)
#block(text(15pt, weight: "bold", c.name))
#table(
  columns: (22mm, 1fr),
  stroke: none,
  inset: (x: 0pt, y: 1.6pt),
  text(fill: muted)[input file], mono(c.input_path),
  text(fill: muted)[SHA-256], mono(c.sha256),
  text(fill: muted)[date], [#c.date],
  text(fill: muted)[versions], [#c.versions],
  text(fill: muted)[result schema], [version #c.schema_version],
)

// ---- verdict --------------------------------------------------------------------------------
#block(
  width: 100%,
  fill: tone.at(1),
  stroke: (left: 4pt + tone.at(0)),
  inset: (x: 9pt, y: 8pt),
  radius: 2pt,
  breakable: false,
)[
  #text(15pt, weight: "bold", fill: tone.at(0), c.verdict_label)
  #h(6pt) #text(8pt, fill: muted)[exit code #c.exit_code]
  #v(0.2em)
  #text(9.2pt, c.claim)
  #if c.qualifiers.len() > 0 [
    #block(
      width: 100%,
      fill: tones.not_certified.at(1),
      stroke: 0.6pt + tones.not_certified.at(0),
      inset: (x: 6pt, y: 4pt),
      radius: 2pt,
    )[
      #set text(8.4pt, fill: tones.not_certified.at(0))
      #text(weight: "bold")[Weak certificate] (How strong a certificate is, in Verdicts and JSON): the proof holds, but proves little.
      #list(..c.qualifiers.map(q => [#q]))
    ]
  ]

  #c.margin
  #if c.reasons.len() > 0 [
    #set text(8pt)
    #list(..c.reasons.map(r => [#r]))
  ]
]

// ---- evidence -------------------------------------------------------------------------------
= 1. Evidence
#table(
  columns: (28mm, 11mm, 23mm, 1.3fr, 1fr),
  fill: (_, y) => if y == 0 { soft },
  table.header(..("analysis", "sound", "result", "margin", "reason").map(h => strong(h))),
  ..c.evidence.map(r => (
    [#strong(r.analysis) \ #text(7pt, fill: muted, r.method)],
    [#r.sound],
    text(8pt, weight: "bold", fill: status-colour(r.status), r.result),
    [#r.margin],
    [
      #for q in r.qualifiers [#text(7.6pt, weight: "bold", fill: tones.not_certified.at(0), q) \ ]
      #text(7.6pt, r.reason)
    ],
  )).flatten(),
)

== The paper's own test beside the corrected one
#table(
  columns: (27mm, 1fr, 1fr),
  fill: (x, y) => if y == 0 or x == 0 { soft },
  table.header(..c.comparison.header.map(h => strong(h))),
  ..c.comparison.rows.flatten().map(x => [#x]),
)
#block(
  width: 100%,
  fill: tones.refuted.at(1),
  stroke: (left: 3pt + tones.refuted.at(0)),
  inset: (x: 8pt, y: 6pt),
  breakable: false,
)[#text(weight: "bold")[Audit finding.] #c.audit_note]

// ---- figures --------------------------------------------------------------------------------
= 2. Figures
#for f in data.figures {
  block(breakable: false, width: 100%, above: 0.9em, below: 0.9em)[
    #if f.svg != none {
      // Natural size (the figure was drawn for this page), scaled down only if wider.
      layout(size => {
        let img = image(bytes(f.svg), format: "svg")
        if measure(img).width > size.width {
          image(bytes(f.svg), format: "svg", width: 100%)
        } else {
          align(center, img)
        }
      })
      v(0.1em)
      text(8pt)[#text(weight: "bold")[Figure #str(f.number). #f.title.] #f.caption]
    } else {
      block(width: 100%, inset: 8pt, stroke: (dash: "dashed", paint: rule))[
        #text(8pt)[#text(weight: "bold")[Figure #str(f.number). #f.title.] #text(fill: muted, f.missing)]
      ]
    }
  ]
}

// ---- model and gains ------------------------------------------------------------------------
= 3. Model and gains
== Robot parameters
#grid-table(c.parameters, columns: (14mm, 1fr, 28mm, 14mm))
== Derived constants
#grid-table(c.derived, columns: (14mm, 20mm, 13mm, 1fr, 1fr))
== Gains
#grid-table(c.gains, columns: (12mm, 1fr, 1fr, 1fr))
== Reference
#grid-table(c.reference, columns: (45mm, 1fr, 40mm))
== Case
#grid-table(c.case, columns: (45mm, 1fr, 40mm))
#if c.robust != none [
  == Plant box (robust analysis; see Robust accuracy in the documentation)
  #grid-table(c.robust, columns: (70mm, 1fr, 30mm))
]
== Formulas used
#table(
  columns: (28mm, 1fr),
  stroke: none,
  inset: (x: 0pt, y: 2.5pt),
  ..c.formulas.map(f => (
    text(weight: "bold", f.title),
    [#f.text \ #text(7.4pt, fill: muted, f.source)],
  )).flatten(),
)

// ---- what would make it pass, and the closing note ------------------------------------------
// The section and the closing note are kept on one page when they fit on one, so that the note
// never sits alone on a last page; a section longer than a page breaks as usual.
#let closing = [
  = 4. #c.remedy_title
  #c.remedy_intro
  #list(..c.remedies.map(r => [
    #r.condition
    #if r.change != "" [ \ #text(weight: "bold")[Change:] #r.change]
  ]))
  #if c.warnings.len() > 0 [
    == Warnings about the input
    #list(..c.warnings.map(w => [#w]))
  ]

  #v(1.2em)
  #line(length: 100%, stroke: 0.5pt + rule)
  #text(7.4pt, fill: muted)[#c.origin Sound analyses may certify; the linearised check and the
  simulation may only refute or corroborate; the paper's test is shown for comparison only.
  Equation numbers are the paper's; its errata are in the documentation's page What the paper gets wrong.]
]
#layout(size => {
  let height = measure(block(width: size.width, closing)).height
  block(width: 100%, breakable: height > 0.95 * size.height, closing)
})
