"use strict";
// The report's table: filtered, sorted and paged here, from the JSON in #report-data.
// Every text from the data is set with textContent or as an attribute value, never as
// markup: a file named <script>... shows as those characters.
(function () {
  var data = JSON.parse(document.getElementById("report-data").textContent);
  var rows = data.rows;
  var columns = data.columns;
  var state = { status: "", code: "", folder: "", text: "", sort: "key", dir: 1, page: 0, size: 100 };
  var open = {};  // keys of the rows whose details are shown

  function byId(id) { return document.getElementById(id); }

  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    if (attrs) { for (var k in attrs) { if (attrs[k] !== null && attrs[k] !== undefined) e.setAttribute(k, attrs[k]); } }
    if (text !== undefined && text !== null) e.textContent = String(text);
    return e;
  }

  function options(select, values) {
    values.forEach(function (v) { select.appendChild(el("option", { value: v[0] }, v[1])); });
  }

  var statuses = [];
  rows.forEach(function (r) { if (statuses.indexOf(r.status) < 0) statuses.push(r.status); });
  statuses.sort();
  options(byId("f-status"), [["", "all"]].concat(statuses.map(function (s) { return [s, s]; })));
  options(byId("f-code"), [["", "all"], ["*", "any problem"], ["-", "no problem"]]
    .concat(data.codes.map(function (c) { return [c, c]; })));
  options(byId("f-folder"), [["", "all"]].concat(data.folders.map(function (f) { return [f, f + "/"]; })));

  // The sortable columns: [key, title]; the statistics' between time and problems.
  var heads = [["key", "file"], ["status", "status"], ["seconds", "time (s)"]]
    .concat(columns.map(function (c) { return ["stat:" + c, c.replace(/_/g, " ")]; }))
    .concat([["problems", "problems"], ["textures", "missing textures"], ["unhandled", "unhandled"]]);

  function value(row, key) {
    if (key === "key" || key === "status") return row[key];
    if (key === "seconds") return row.seconds;
    if (key === "problems") return row.problem_count;
    if (key === "textures") return row.texture_count;
    if (key === "unhandled") return row.unhandled.length;
    return row.stats[key.slice(5)] || 0;
  }

  var headRow = byId("files").querySelector("thead tr");
  headRow.appendChild(el("th", { "class": "pic" }, "picture"));
  heads.forEach(function (h) {
    var th = el("th", { "data-sort": h[0] });
    var b = el("button", { type: "button" }, h[1]);
    b.addEventListener("click", function () {
      if (state.sort === h[0]) state.dir = -state.dir;
      else { state.sort = h[0]; state.dir = (h[0] === "key" || h[0] === "status") ? 1 : -1; }
      state.page = 0;
      render();
    });
    th.appendChild(b);
    headRow.appendChild(th);
  });
  headRow.appendChild(el("th", null, ""));

  function matches(row) {
    if (state.status && row.status !== state.status) return false;
    if (state.code === "*" && !row.problem_count) return false;
    if (state.code === "-" && row.problem_count) return false;
    if (state.code && state.code !== "*" && state.code !== "-" && row.codes.indexOf(state.code) < 0) return false;
    if (state.folder && row.folder !== state.folder && row.folder.indexOf(state.folder + "/") !== 0) return false;
    if (state.text) {
      var t = state.text.toLowerCase();
      if (row.key.toLowerCase().indexOf(t) < 0 && row.input.toLowerCase().indexOf(t) < 0) return false;
    }
    return true;
  }

  function compare(a, b) {
    var x = value(a, state.sort), y = value(b, state.sort);
    if (x < y) return -state.dir;
    if (x > y) return state.dir;
    return a.key < b.key ? -1 : a.key > b.key ? 1 : 0;
  }

  function list(title, items) {
    var f = document.createDocumentFragment();
    if (!items.length) return f;
    f.appendChild(el("h3", null, title));
    var ul = el("ul");
    items.forEach(function (t) { ul.appendChild(el("li", null, t)); });
    f.appendChild(ul);
    return f;
  }

  // A file's textures: the path the .ase wrote, how it was found (or "not found"), the
  // file found and, in a Maya project, the path the .ma names.
  function textureTable(textures) {
    var f = document.createDocumentFragment();
    if (!textures.length) return f;
    var found = textures.filter(function (t) { return t.found !== null; }).length;
    f.appendChild(el("h3", null, "textures: " + found + " found, " + (textures.length - found) + " not found"));
    var table = el("table", { "class": "small textures" });
    var head = el("tr");
    ["path in the .ase", "found by", "file found", "in the project"].forEach(function (h) { head.appendChild(el("th", null, h)); });
    table.appendChild(head);
    textures.forEach(function (t) {
      var tr = el("tr", { "class": "texture " + (t.found === null ? "texture-missing" : "texture-found"), "data-rule": t.rule });
      tr.appendChild(el("td", { "class": "t-path" }, t.path));
      tr.appendChild(el("td", { "class": "t-rule" }, t.found === null ? "not found" : t.rule.replace(/_/g, " ")));
      tr.appendChild(el("td", { "class": "t-found" }, t.found === null ? "" : t.found));
      tr.appendChild(el("td", { "class": "t-project" }, t.project_path || ""));
      table.appendChild(tr);
    });
    f.appendChild(table);
    return f;
  }

  function details(row, span) {
    var tr = el("tr", { "class": "details", "data-key": row.key });
    var td = el("td", { colspan: String(span) });
    if (row.error) td.appendChild(el("p", { "class": "error" }, "error " + row.error));
    if (row.picture_error) td.appendChild(el("p", { "class": "error" }, "not drawn: " + row.picture_error));
    if (!row.recorded) td.appendChild(el("p", null, "converted before report records were kept: convert with --force for its problems and counts"));
    td.appendChild(el("p", null, "source " + row.input + (row.finished ? "  (converted " + row.finished + ")" : "")));
    row.problems.forEach(function (p) {
      var more = p.count > p.messages.length ? " (first " + p.messages.length + ")" : "";
      td.appendChild(list(p.code + ": " + p.count + " " + p.severity + (p.count > 1 ? "s" : "") + more, p.messages));
    });
    td.appendChild(textureTable(row.texture_list));
    td.appendChild(list("keyword paths no plugin handled", row.unhandled.map(function (u) {
      return u.path + "  x" + u.count + "  (first " + u.first + ")";
    })));
    var stats = Object.keys(row.stats).sort().map(function (k) { return k + ": " + row.stats[k]; });
    td.appendChild(list("counts", stats));
    tr.appendChild(td);
    return tr;
  }

  function num(n, cls) { return el("td", { "class": "n" + (cls && n ? " " + cls : "") }, n); }

  function rowElement(row) {
    var tr = el("tr", { "class": "file-row", "data-key": row.key, "data-status": row.status });
    var pic = el("td", { "class": "pic" });
    if (row.thumb) {
      var b = el("button", { type: "button", title: "larger picture" });
      b.appendChild(el("img", { src: row.thumb, loading: "lazy", width: "64", height: "64", alt: row.name }));
      b.addEventListener("click", function () { show(row); });
      pic.appendChild(b);
    } else {
      pic.appendChild(el("span", { "class": "nopic", title: row.picture_error || "" },
        row.ma ? (row.picture_error ? "not drawn" : "no picture") : "no output"));
    }
    tr.appendChild(pic);
    var file = el("td", { "class": "file" });
    file.appendChild(el("div", { "class": "name" }, row.name));
    if (row.folder) file.appendChild(el("div", { "class": "folder" }, row.folder + "/"));
    var links = el("div", { "class": "links" });
    if (row.ma) links.appendChild(el("a", { href: row.ma, "class": "l-ma" }, ".ma"));
    if (row.src) links.appendChild(el("a", { href: row.src, "class": "l-src" }, "source"));
    if (row.preview) links.appendChild(el("a", { href: row.preview, "class": "l-preview" }, "preview"));
    file.appendChild(links);
    tr.appendChild(file);
    tr.appendChild(el("td", { "class": "status status-" + row.status }, row.status));
    tr.appendChild(el("td", { "class": "n" }, row.seconds.toFixed(2)));
    columns.forEach(function (c) { tr.appendChild(num(row.stats[c] || 0)); });
    tr.appendChild(num(row.problem_count, "has"));
    tr.appendChild(num(row.texture_count, "has"));
    tr.appendChild(num(row.unhandled.length, "has"));
    var t = el("td");
    var toggle = el("button", { type: "button", "class": "toggle", "aria-expanded": open[row.key] ? "true" : "false" },
      open[row.key] ? "hide" : "details");
    toggle.addEventListener("click", function () { open[row.key] = !open[row.key]; render(); });
    t.appendChild(toggle);
    tr.appendChild(t);
    return tr;
  }

  function render() {
    var shown = rows.filter(matches).sort(compare);
    var pages = Math.max(1, Math.ceil(shown.length / state.size));
    state.page = Math.min(state.page, pages - 1);
    var first = state.page * state.size;
    var body = document.createDocumentFragment();
    var span = heads.length + 2;
    shown.slice(first, first + state.size).forEach(function (row) {
      body.appendChild(rowElement(row));
      if (open[row.key]) body.appendChild(details(row, span));
    });
    var tbody = byId("files").querySelector("tbody");
    tbody.textContent = "";
    tbody.appendChild(body);
    headRow.querySelectorAll("th[data-sort]").forEach(function (th) {
      if (th.getAttribute("data-sort") === state.sort) th.setAttribute("aria-sort", state.dir > 0 ? "ascending" : "descending");
      else th.removeAttribute("aria-sort");
    });
    byId("shown").textContent = shown.length + " of " + rows.length + " files";
    byId("page").textContent = shown.length ? "rows " + (first + 1) + "\u2013" + Math.min(first + state.size, shown.length) +
      " of " + shown.length + ", page " + (state.page + 1) + " of " + pages : "no file matches";
    byId("prev").disabled = state.page === 0;
    byId("next").disabled = state.page >= pages - 1;
  }

  function show(row) {
    var box = byId("lightbox");
    box.querySelector("img").setAttribute("src", row.preview);
    box.querySelector("img").setAttribute("alt", row.name);
    var caption = box.querySelector("p");
    caption.textContent = row.key + "  ";
    caption.appendChild(el("a", { href: row.preview }, "open the picture"));
    box.hidden = false;
  }
  byId("lightbox").addEventListener("click", function (e) { if (e.target.tagName !== "A") byId("lightbox").hidden = true; });
  document.addEventListener("keydown", function (e) { if (e.key === "Escape") byId("lightbox").hidden = true; });

  function bind(id, key, parse) {
    var input = byId(id);
    input.addEventListener(input.tagName === "INPUT" ? "input" : "change", function () {
      state[key] = parse ? parse(input.value) : input.value;
      state.page = 0;
      render();
    });
  }
  bind("f-status", "status");
  bind("f-code", "code");
  bind("f-folder", "folder");
  bind("f-text", "text");
  bind("f-size", "size", function (v) { return parseInt(v, 10); });
  // The totals' buttons set a filter: a status, or a problem code.
  document.querySelectorAll("[data-filter]").forEach(function (b) {
    b.addEventListener("click", function () {
      var id = b.getAttribute("data-filter");
      byId(id).value = b.getAttribute("data-value");
      byId(id).dispatchEvent(new Event("change"));
      byId("controls").scrollIntoView();
    });
  });
  byId("prev").addEventListener("click", function () { state.page -= 1; render(); });
  byId("next").addEventListener("click", function () { state.page += 1; render(); });
  render();
}());
