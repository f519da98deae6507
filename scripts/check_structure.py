#!/usr/bin/env python3
"""Structure check of the pickplace sources (STYLE.md "Layout" and "Avoid the god object").

Checks, on every .cc/.h outside tests/, bench/ and fuzz/ (and outside hidden folders and build
trees, i.e. folders holding a CMakeCache.txt):
  size      no function longer than MAX_FUNCTION_LINES lines, no file longer than
            MAX_FILE_LINES lines;
  layers    a folder includes (#include "...") and links (target_link_libraries) only the
            folders LAYERS allows it, and no two folders depend on each other in a cycle;
  headers   PCL, OpenCV, OMPL and Bullet headers are included only from .cc files, so that their
            types stay out of the interfaces other libraries compile against.

Prints one line per finding and exits 1 when there is any, 0 when there is none, 2 on bad usage.
Standard library only (CI runs it before any package is installed).

How a function's length is counted: from the line of the first token of its declaration (the
`template <...>` header, specifiers and return type included; comments above it not) to the line
of its closing brace, both included. A function is a body at namespace or class scope: free
functions, member functions defined in or out of their class, constructors (the initializer list
belongs to the signature), operators and conversion functions. Lambdas and local classes count as
part of the function they are written in; a lambda that initializes a namespace-scope variable is
not a function. Comments, string and character literals (raw strings included) and preprocessor
lines are skipped before braces are matched.
"""

import argparse
import os
import re
import sys

MAX_FUNCTION_LINES = 150
MAX_FILE_LINES = 800

# Top-level folders whose code is exempt from every check (tests may include anything).
EXEMPT_DIRS = ("tests", "bench", "fuzz")
SOURCE_SUFFIXES = (".cc", ".h", ".cpp", ".hpp", ".cxx", ".hh")

# The layer table: which project folder may include (and link) which. It is written down here,
# not derived from the build, because the build only says what the code does today; the table
# says what it is meant to do (docs/architecture.md, "Layers": dependencies point one way), so that a new
# include that bends the graph fails CI instead of quietly becoming the new normal. A file
# belongs to the longest folder below that holds it; a folder may always use itself.
#   planning/hpn is the domain-free HPN engine: it knows nothing of the project.
#   planning/motion and segmentation work on the world model only.
#   pipeline (Perception) runs segmentation into the world model.
#   drivers (pcd, pictures, sim, robot.h) produce clouds and execute motions: world model, the
#     perception pipeline and motion types, as they do today.
#   drivers/ros converts ROS 1 messages to and from those drivers.
#   executive (executor, primitive runner, safety gate, task run, trials) drives a robot with
#     plans: everything but apps.
#   apps is the command line on top of it all.
LAYERS = {
    "worldmodel": set(),
    "planning/hpn": set(),
    "planning/motion": {"worldmodel"},
    "planning/pickplace": {"planning/hpn", "planning/motion", "worldmodel"},
    "segmentation": {"worldmodel"},
    "pipeline": {"segmentation", "worldmodel"},
    "drivers": {"worldmodel", "pipeline", "planning/motion"},
    "drivers/ros": {"drivers", "pipeline", "worldmodel"},
    "executive": {
        "worldmodel", "segmentation", "pipeline", "planning/hpn", "planning/motion",
        "planning/pickplace", "drivers", "drivers/ros",
    },
    "apps": {
        "worldmodel", "segmentation", "pipeline", "planning/hpn", "planning/motion",
        "planning/pickplace", "drivers", "drivers/ros", "executive",
    },
}

# Third-party headers that may appear only in .cc files (include path prefixes and exact names).
HEAVY_HEADER_PREFIXES = (
    "pcl/", "opencv2/", "ompl/", "Bullet", "LinearMath/", "BulletCollision/", "BulletDynamics/",
)
HEAVY_HEADER_NAMES = ("btBulletDynamicsCommon.h", "btBulletCollisionCommon.h")


# ---------------------------------------------------------------------------------------------
# Lexer: C++ tokens with line numbers, comments and preprocessor lines skipped.

class Token:
    __slots__ = ("kind", "text", "line")

    def __init__(self, kind, text, line):
        self.kind = kind  # "id", "num", "str", "chr", "punct"
        self.text = text
        self.line = line

    def __repr__(self):
        return "%s(%r)@%d" % (self.kind, self.text, self.line)


PUNCTUATORS = sorted(
    ["::", "->*", "->", ".*", "...", "==", "!=", "<=", ">=", "&&", "||", "+=", "-=", "*=", "/=",
     "%=", "&=", "|=", "^=", "<<=", ">>=", "<<", ">>", "++", "--"],
    key=len, reverse=True)
RAW_STRING_PREFIXES = ("R", "u8R", "uR", "UR", "LR")
STRING_PREFIXES = ("u8", "u", "U", "L")


class LexError(Exception):
    pass


def lex(text):
    """Returns (tokens, directives): directives are (line, text) of preprocessor lines."""
    tokens = []
    directives = []
    i = 0
    n = len(text)
    line = 1
    at_line_start = True  # only whitespace since the last newline

    def skip_block_comment(j, ln):
        end = text.find("*/", j + 2)
        if end < 0:
            raise LexError("unterminated comment at line %d" % ln)
        return end + 2, ln + text.count("\n", j, end + 2)

    def skip_quoted(j, ln, quote):
        # j is at the opening quote; returns the index past the closing quote.
        k = j + 1
        while k < n:
            c = text[k]
            if c == "\\":
                if k + 1 < n and text[k + 1] == "\n":
                    ln += 1
                k += 2
                continue
            if c == quote:
                return k + 1, ln
            if c == "\n":
                raise LexError("unterminated literal at line %d" % ln)
            k += 1
        raise LexError("unterminated literal at line %d" % ln)

    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
            at_line_start = True
            continue
        if c in " \t\r\f\v":
            i += 1
            continue
        if c == "\\" and i + 1 < n and text[i + 1] == "\n":  # line splice
            i += 2
            line += 1
            continue
        if text.startswith("//", i):
            end = text.find("\n", i)
            i = n if end < 0 else end
            continue
        if text.startswith("/*", i):
            i, line = skip_block_comment(i, line)
            continue
        if c == "#" and at_line_start:
            # A directive runs to the end of the line, with splices and comments.
            start_line = line
            parts = []
            j = i
            while j < n:
                d = text[j]
                if d == "\n":
                    break
                if d == "\\" and j + 1 < n and text[j + 1] == "\n":
                    j += 2
                    line += 1
                    parts.append(" ")
                    continue
                if text.startswith("//", j):
                    end = text.find("\n", j)
                    j = n if end < 0 else end
                    break
                if text.startswith("/*", j):
                    j, line = skip_block_comment(j, line)
                    parts.append(" ")
                    continue
                if d in "\"'":
                    k, line = skip_quoted(j, line, d)
                    parts.append(text[j:k])
                    j = k
                    continue
                parts.append(d)
                j += 1
            directives.append((start_line, "".join(parts)))
            i = j
            continue
        at_line_start = False
        if c.isalpha() or c == "_":
            j = i + 1
            while j < n and (text[j].isalnum() or text[j] == "_"):
                j += 1
            word = text[i:j]
            if j < n and text[j] == '"' and word in RAW_STRING_PREFIXES:
                m = re.compile(r'"([^()\\\s]{0,16})\(').match(text, j)
                if not m:
                    raise LexError("bad raw string at line %d" % line)
                close = ")" + m.group(1) + '"'
                end = text.find(close, m.end())
                if end < 0:
                    raise LexError("unterminated raw string at line %d" % line)
                end += len(close)
                tokens.append(Token("str", text[i:end], line))
                line += text.count("\n", i, end)
                i = end
                continue
            if j < n and text[j] in "\"'" and word in STRING_PREFIXES:
                k, line2 = skip_quoted(j, line, text[j])
                tokens.append(Token("str" if text[j] == '"' else "chr", text[i:k], line))
                line = line2
                i = k
                continue
            tokens.append(Token("id", word, line))
            i = j
            continue
        if c.isdigit() or (c == "." and i + 1 < n and text[i + 1].isdigit()):
            # A pp-number: digits, letters, '.', exponent signs and ' digit separators.
            j = i + 1
            while j < n:
                d = text[j]
                if d.isalnum() or d in "._":
                    j += 1
                elif d in "+-" and text[j - 1] in "eEpP":
                    j += 1
                elif d == "'" and j + 1 < n and (text[j + 1].isalnum() or text[j + 1] == "_"):
                    j += 1
                else:
                    break
            tokens.append(Token("num", text[i:j], line))
            i = j
            continue
        if c in "\"'":
            k, line2 = skip_quoted(i, line, c)
            tokens.append(Token("str" if c == '"' else "chr", text[i:k], line))
            line = line2
            i = k
            continue
        for p in PUNCTUATORS:
            if text.startswith(p, i):
                tokens.append(Token("punct", p, line))
                i += len(p)
                break
        else:
            tokens.append(Token("punct", c, line))
            i += 1
    return tokens, directives


# ---------------------------------------------------------------------------------------------
# Scanner: function bodies at namespace and class scope.

class ParseError(Exception):
    pass


# Identifiers that take a parenthesized argument in a declaration without naming a function.
NOT_FUNCTION_NAMES = {
    "decltype", "sizeof", "alignof", "alignas", "noexcept", "__attribute__", "__declspec",
    "throw", "static_assert", "requires", "explicit", "__typeof__", "typeof",
}
CLASS_KEYS = {"class", "struct", "union"}
OPENERS = {"(": ")", "[": "]", "{": "}"}


def match_close(tokens, i):
    """Index of the token closing the bracket at tokens[i] ((, [ or {), nesting all three."""
    stack = []
    n = len(tokens)
    j = i
    while j < n:
        t = tokens[j].text if tokens[j].kind == "punct" else None
        if t in OPENERS:
            stack.append(OPENERS[t])
        elif t in (")", "]", "}"):
            if not stack or stack[-1] != t:
                raise ParseError("unbalanced '%s' at line %d" % (t, tokens[j].line))
            stack.pop()
            if not stack:
                return j
        j += 1
    raise ParseError("unclosed '%s' at line %d" % (tokens[i].text, tokens[i].line))


def skip_angles(head, k):
    """head[k] is '<': index past the matching '>' (parentheses nest, '>>' closes two)."""
    depth = 0
    n = len(head)
    while k < n:
        t = head[k].text if head[k].kind == "punct" else None
        if t == "<":
            depth += 1
        elif t == ">":
            depth -= 1
        elif t == ">>":
            depth -= 2
        elif t in ("(", "["):
            k = match_close(head, k)
        if depth <= 0:
            return k + 1
        k += 1
    return n


def strip_template_headers(head):
    """Drops leading `template <...>` headers (and `export`); returns the rest."""
    k = 0
    while k < len(head) and head[k].text in ("template", "export") and head[k].kind == "id":
        if head[k].text == "template" and k + 1 < len(head) and head[k + 1].text == "<":
            k = skip_angles(head, k + 1)
        else:
            k += 1
    return head[k:]


def find_parameter_list(head):
    """Index in head of the '(' opening a function's parameter list, or None.

    It is the first '(' outside brackets, template arguments and attributes whose name before
    it is an identifier other than decltype, alignas and friends, or an operator's symbol.
    """
    depth_angle = 0
    k = 0
    n = len(head)
    while k < n:
        tok = head[k]
        t = tok.text
        if tok.kind == "id" and t == "operator":
            # operator() / operator[] / operator new[] / operator== / operator bool ...
            j = k + 1
            if j < n and head[j].text == "(" and j + 1 < n and head[j + 1].text == ")":
                j += 2
            elif j < n and head[j].text == "[" and j + 1 < n and head[j + 1].text == "]":
                j += 2
            while j < n and head[j].text != "(":
                j += 1
            return j if j < n and depth_angle == 0 else None
        if tok.kind == "punct":
            if t in ("[", "{"):
                k = match_close(head, k) + 1
                continue
            if t == "(":
                prev = head[k - 1] if k > 0 else None
                if depth_angle == 0 and prev is not None and (
                        (prev.kind == "id" and prev.text not in NOT_FUNCTION_NAMES) or
                        prev.text == ">"):
                    return k
                k = match_close(head, k) + 1
                continue
            if t == "<" and k > 0 and (head[k - 1].kind == "id" or head[k - 1].text == ">"):
                depth_angle += 1
            elif t == ">" and depth_angle > 0:
                depth_angle -= 1
            elif t == ">>" and depth_angle > 0:
                depth_angle = max(0, depth_angle - 2)
        k += 1
    return None


def function_name(head, paren):
    """The (qualified) name before the parameter list at head[paren]."""
    # Find where the name ends: the operator keyword or the identifier before '('.
    k = paren - 1
    op = None
    for j in range(paren - 1, -1, -1):
        if head[j].kind == "id" and head[j].text == "operator":
            op = j
            break
        if head[j].text in (";", "{", "}"):
            break
    if op is not None:
        name = "operator" + "".join(
            (" " + t.text) if t.kind == "id" else t.text for t in head[op + 1:paren])
        k = op - 1
    else:
        if head[k].text == ">":  # an explicit specialization f<int>(...)
            depth = 0
            while k >= 0:
                if head[k].text == ">":
                    depth += 1
                elif head[k].text == ">>":
                    depth += 2
                elif head[k].text == "<":
                    depth -= 1
                    if depth == 0:
                        break
                k -= 1
            k -= 1
        name = head[k].text
        if k > 0 and head[k - 1].text == "~":
            name = "~" + name
            k -= 1
        k -= 1
    # Qualifiers: A::B::name or A<T>::name.
    while k >= 1 and head[k].text == "::":
        j = k - 1
        if head[j].text in (">", ">>"):
            depth = 0
            while j >= 0:
                if head[j].text == ">":
                    depth += 1
                elif head[j].text == ">>":
                    depth += 2
                elif head[j].text == "<":
                    depth -= 1
                    if depth <= 0:
                        break
                j -= 1
            j -= 1
        if j < 0 or head[j].kind != "id":
            break
        name = head[j].text + "::" + name
        k = j - 1
    return name


def has_top_level_assign(head):
    k = 0
    n = len(head)
    while k < n:
        t = head[k]
        if t.kind == "punct":
            if t.text in OPENERS:
                k = match_close(head, k) + 1
                continue
            if t.text == "=" and not (k > 0 and head[k - 1].text == "operator"):
                return True
        k += 1
    return False


def has_initializer_list(head, paren):
    """True when a ':' (a constructor's member initializer list) follows the parameters."""
    k = match_close(head, paren) + 1
    n = len(head)
    while k < n:
        t = head[k]
        if t.kind == "punct":
            if t.text == ":":
                return True
            if t.text in OPENERS:
                k = match_close(head, k) + 1
                continue
        k += 1
    return False


def classify(head):
    """What a '{' after these declaration tokens opens: namespace, class, enum, function, other."""
    if not head:
        return "other", None
    if head[0].kind == "id" and head[0].text in ("namespace", "inline") and any(
            t.text == "namespace" for t in head[:2]):
        return "namespace", None
    if head[0].text == "extern" and all(t.kind == "str" for t in head[1:]):
        return "namespace", None  # extern "C" { ... }
    rest = strip_template_headers(head)
    if has_top_level_assign(rest):
        return "other", None  # an initializer, a lambda stored in a variable, a using = ...
    lead = [t for t in rest if t.text not in ("typedef",)]
    # Skip leading attributes [[...]].
    while len(lead) >= 2 and lead[0].text == "[" and lead[1].text == "[":
        lead = lead[match_close(lead, 0) + 1:]
    paren = find_parameter_list(rest)
    if lead and lead[0].kind == "id" and lead[0].text == "enum":
        return "enum", None
    if lead and lead[0].kind == "id" and lead[0].text in CLASS_KEYS and paren is None:
        name = None
        for t in lead[1:]:
            if t.kind == "id" and t.text not in ("final", "alignas"):
                name = t.text
                break
            if t.text in (":", "<"):
                break
        return "class", name
    if paren is not None:
        return "function", paren + len(head) - len(rest)  # an index into head
    return "other", None


def scan_functions(tokens):
    """Yields (start_line, end_line, name) of every function body at namespace or class scope."""
    found = []

    def scan_scope(i, class_names, closing):
        """Scans declarations from tokens[i] to the '}' closing the scope (or the end)."""
        head = []
        n = len(tokens)
        while i < n:
            tok = tokens[i]
            t = tok.text if tok.kind == "punct" else None
            if t == "}":
                if closing:
                    return i + 1
                raise ParseError("unbalanced '}' at line %d" % tok.line)
            if t == ";":
                head = []
                i += 1
                continue
            if (t == ":" and class_names and len(head) == 1 and
                    head[0].text in ("public", "private", "protected")):
                head = []
                i += 1
                continue
            if t in ("(", "["):
                end = match_close(tokens, i)
                head.extend(tokens[i:end + 1])
                i = end + 1
                continue
            if t != "{":
                head.append(tok)
                i += 1
                continue
            kind, detail = classify(head)
            if kind == "namespace":
                i = scan_scope(i + 1, class_names, True)
                head = []
                continue
            if kind == "class":
                i = scan_scope(i + 1, class_names + [detail or "(anonymous)"], True)
                # The declaration goes on after the class body: `} name;`.
                head.append(Token("punct", "}", tokens[i - 1].line))
                continue
            if kind == "function":
                paren = detail
                prev = head[-1] if head else None
                if (has_initializer_list(head, paren) and prev is not None and
                        prev.text not in (")", "}")):
                    # A member initialized with braces: `: member_{value}`.
                    end = match_close(tokens, i)
                    head.extend(tokens[i:end + 1])
                    i = end + 1
                    continue
                end = match_close(tokens, i)
                name = function_name(head, paren)
                if class_names and "::" not in name:
                    name = class_names[-1] + "::" + name
                found.append((head[0].line, tokens[end].line, name))
                i = end + 1
                head = []
                continue
            # enum bodies, brace initializers at namespace scope: skip, the declaration goes on.
            end = match_close(tokens, i)
            head.extend(tokens[i:end + 1])
            i = end + 1
        if closing:
            raise ParseError("unclosed scope at end of file")
        return i

    scan_scope(0, [], False)
    return found


# ---------------------------------------------------------------------------------------------
# The project's files.

def is_build_tree(path):
    return os.path.exists(os.path.join(path, "CMakeCache.txt"))


def project_files(root, suffixes):
    """Root-relative paths (with '/') of the files to check, sorted."""
    out = []
    for dirpath, dirnames, filenames in os.walk(root):
        rel_dir = os.path.relpath(dirpath, root)
        rel_dir = "" if rel_dir == "." else rel_dir.replace(os.sep, "/")
        keep = []
        for d in dirnames:
            if d.startswith(".") or (not rel_dir and d in EXEMPT_DIRS):
                continue
            if d == "build" or d.startswith("build-") or is_build_tree(os.path.join(dirpath, d)):
                continue
            keep.append(d)
        dirnames[:] = sorted(keep)
        for f in sorted(filenames):
            if f.endswith(suffixes):
                out.append((rel_dir + "/" + f) if rel_dir else f)
    return sorted(out)


def read_text(root, rel):
    with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
        return f.read()


def layer_of(rel_path):
    """The LAYERS folder that holds a root-relative path (the longest), or None."""
    best = None
    for layer in LAYERS:
        if rel_path == layer or rel_path.startswith(layer + "/"):
            if best is None or len(layer) > len(best):
                best = layer
    return best


INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def includes_of(directives):
    """(line, delimiter, path) of the #include directives."""
    out = []
    for line, text in directives:
        m = INCLUDE_RE.match(text)
        if m:
            out.append((line, m.group(1), m.group(2).strip()))
    return out


def resolve_project_include(root, rel_file, delim, path):
    """Root-relative path of a project header, or None for a third-party one."""
    if delim == '"':
        here = os.path.dirname(rel_file)
        local = os.path.normpath(os.path.join(here, path)).replace(os.sep, "/")
        if here and os.path.exists(os.path.join(root, local)) and not local.startswith(".."):
            return local
    path = os.path.normpath(path).replace(os.sep, "/")
    if layer_of(path) is not None:
        return path
    return None


# ---------------------------------------------------------------------------------------------
# CMake: targets and their links.

CMAKE_COMMAND_RE = re.compile(r"\b(add_library|add_executable|target_link_libraries)\s*\(",
                              re.IGNORECASE)


def cmake_strip_comments(text):
    out = []
    for raw in text.split("\n"):
        in_quote = False
        cut = len(raw)
        for k, ch in enumerate(raw):
            if ch == '"':
                in_quote = not in_quote
            elif ch == "#" and not in_quote:
                cut = k
                break
        out.append(raw[:cut])
    return "\n".join(out)


def cmake_commands(text):
    """(command, args, line) of add_library/add_executable/target_link_libraries calls."""
    text = cmake_strip_comments(text)
    out = []
    for m in CMAKE_COMMAND_RE.finditer(text):
        depth = 1
        k = m.end()
        while k < len(text) and depth:
            if text[k] == "(":
                depth += 1
            elif text[k] == ")":
                depth -= 1
            k += 1
        args = text[m.end():k - 1].split()
        out.append((m.group(1).lower(), args, text.count("\n", 0, m.start()) + 1))
    return out


def cmake_edges(root):
    """(cmake file, line, target, dependency, from layer, to layer) of project links."""
    files = [f for f in project_files(root, ("CMakeLists.txt", ".cmake"))
             if layer_of(f) is not None]
    target_layer = {}
    parsed = []
    for rel in files:
        cmds = cmake_commands(read_text(root, rel))
        parsed.append((rel, cmds))
        for cmd, args, _ in cmds:
            if cmd in ("add_library", "add_executable") and args:
                if len(args) >= 3 and args[1] == "ALIAS":
                    target_layer[args[0]] = ("alias", args[2])
                else:
                    target_layer[args[0]] = layer_of(rel)
    def layer_of_target(name):
        value = target_layer.get(name)
        if isinstance(value, tuple):
            value = target_layer.get(value[1])
        return value
    edges = []
    for rel, cmds in parsed:
        for cmd, args, line in cmds:
            if cmd != "target_link_libraries" or not args:
                continue
            src = layer_of_target(args[0])
            if src is None:
                continue
            for dep in args[1:]:
                dst = layer_of_target(dep)
                if dst is not None and dst != src:
                    edges.append((rel, line, args[0], dep, src, dst))
    return edges


# ---------------------------------------------------------------------------------------------
# The checks.

def find_cycles(graph):
    """Strongly connected components with more than one node (Tarjan), each sorted."""
    index = {}
    low = {}
    stack = []
    on_stack = set()
    comps = []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(comps)


def check(root):
    """Returns (findings by check, summary of what was checked)."""
    findings = {"size": [], "layers": [], "headers": [], "parse": []}
    sources = project_files(root, SOURCE_SUFFIXES)
    graph = {}
    functions = 0
    for rel in sources:
        text = read_text(root, rel)
        lines = text.count("\n") + (0 if text.endswith("\n") or not text else 1)
        if lines > MAX_FILE_LINES:
            findings["size"].append("%s: file has %d lines (max %d)" %
                                    (rel, lines, MAX_FILE_LINES))
        try:
            tokens, directives = lex(text)
            found = scan_functions(tokens)
        except (LexError, ParseError) as e:
            findings["parse"].append("%s: cannot scan: %s" % (rel, e))
            # Still check its includes, read line by line.
            found = []
            directives = [(k + 1, l) for k, l in enumerate(text.split("\n"))
                          if l.lstrip().startswith("#")]
        functions += len(found)
        for start, end, name in found:
            length = end - start + 1
            if length > MAX_FUNCTION_LINES:
                findings["size"].append("%s:%d: %s is %d lines (max %d)" %
                                        (rel, start, name, length, MAX_FUNCTION_LINES))
        src_layer = layer_of(rel)
        if src_layer is None:
            findings["layers"].append(
                "%s: not in a folder of the layer table (add its folder to LAYERS)" % rel)
        for line, delim, path in includes_of(directives):
            is_header = rel.endswith((".h", ".hpp", ".hh"))
            if is_header and (path.startswith(HEAVY_HEADER_PREFIXES) or
                              path in HEAVY_HEADER_NAMES):
                findings["headers"].append(
                    "%s:%d: header includes %s%s%s (third-party headers belong in .cc files)" %
                    (rel, line, delim, path, ">" if delim == "<" else '"'))
            target = resolve_project_include(root, rel, delim, path)
            dst_layer = layer_of(target) if target else None
            if src_layer is None or dst_layer is None or dst_layer == src_layer:
                continue
            graph.setdefault(src_layer, set()).add(dst_layer)
            if dst_layer not in LAYERS[src_layer]:
                findings["layers"].append(
                    '%s:%d: includes "%s": %s may not use %s' %
                    (rel, line, path, src_layer, dst_layer))
    for rel, line, target, dep, src, dst in cmake_edges(root):
        graph.setdefault(src, set()).add(dst)
        if dst not in LAYERS[src]:
            findings["layers"].append("%s:%d: %s links %s: %s may not use %s" %
                                      (rel, line, target, dep, src, dst))
    for comp in find_cycles(graph):
        findings["layers"].append("cycle between folders: %s" % " <-> ".join(comp))
    summary = "%d files, %d functions" % (len(sources), functions)
    return findings, summary, graph


# ---------------------------------------------------------------------------------------------
# Self-test.

SELF_TESTS = [
    ("free function",
     "int Add(int a, int b) {\n  return a + b;\n}\n",
     [(1, 3, "Add")]),
    ("namespace, qualified member, template header",
     "namespace a::b {\n"
     "template <typename T, typename = void>\n"
     "std::vector<std::pair<T, int>> Foo<T>::Make(const T& x) const {\n"
     "  return {};\n"
     "}\n"
     "}  // namespace a::b\n",
     [(2, 5, "Foo::Make")]),
    ("class with inline members, constructor with initializer list, operators",
     "class Robot : public Base<int> {\n"
     " public:\n"
     "  Robot(int x) : x_{x}, y_(x), v_{1, 2} {\n"
     "    Init();\n"
     "  }\n"
     "  ~Robot() override {}\n"
     "  bool operator==(const Robot& o) const { return x_ == o.x_; }\n"
     "  int operator()(int a) { return a; }\n"
     "  explicit operator bool() const noexcept { return true; }\n"
     "  Robot& operator=(const Robot&) = default;\n"
     "  int Get() const;\n"
     " private:\n"
     "  struct Inner {\n"
     "    int Twice() { return 2; }\n"
     "  };\n"
     "  int x_{0};\n"
     "  std::vector<int> v_ = {1, 2};\n"
     "};\n"
     "int Robot::Get() const {\n"
     "  return x_;\n"
     "}\n",
     [(3, 5, "Robot::Robot"), (6, 6, "Robot::~Robot"), (7, 7, "Robot::operator=="),
      (8, 8, "Robot::operator()"), (9, 9, "Robot::operator bool"),
      (14, 14, "Inner::Twice"), (19, 21, "Robot::Get")]),
    ("lambda inside a function, local struct",
     "void Run() {\n"
     "  auto f = [&](int x) {\n"
     "    return x + 1;\n"
     "  };\n"
     "  struct Local { int G() { return 1; } };\n"
     "  f(1);\n"
     "}\n"
     "void After() {}\n",
     [(1, 7, "Run"), (8, 8, "After")]),
    ("braces in strings, characters, comments, raw strings and preprocessor lines",
     "// void Commented() {\n"
     "/* } { */\n"
     "#define OPEN {\n"
     "#define MULTI(x) \\\n"
     "  { x }\n"
     "const char* s = \"}\";\n"
     "void F() {\n"
     "  char c = '}';\n"
     "  char q = '\\'';\n"
     "  int n = 1'000'000;\n"
     "  const char* r = R\"json({\"a\": \"}\"})json\";\n"
     "  const char* t = u8\"{\";\n"
     "}\n",
     [(7, 13, "F")]),
    ("struct initializer, enum, array initializer and namespace-scope lambda are no functions",
     "struct Params { int a; int b; };\n"
     "const Params kDefault{1, 2};\n"
     "const Params kOther = {3, 4};\n"
     "enum class Mode { kA, kB };\n"
     "static const int kTable[][2] = {{1, 2}, {3, 4}};\n"
     "const auto kLess = [](int a, int b) { return a < b; };\n"
     "std::map<std::string, int> kNames{{\"a\", 1}};\n"
     "extern \"C\" {\n"
     "int CFunction(void) { return 0; }\n"
     "}\n",
     [(9, 9, "CFunction")]),
    ("signature over several lines, trailing return, attributes, default arguments",
     "[[nodiscard]] static\n"
     "std::optional<int>\n"
     "Parse(const std::string& s,\n"
     "      int base = 10, Options o = {}) {\n"
     "  return std::nullopt;\n"
     "}\n"
     "auto Next(int x) -> decltype(x + 1) {\n"
     "  return x + 1;\n"
     "}\n"
     "template <>\n"
     "struct Hash<Key> {\n"
     "  size_t operator()(const Key& k) const { return k.v; }\n"
     "};\n",
     [(1, 6, "Parse"), (7, 9, "Next"), (12, 12, "Hash::operator()")]),
]


def long_function(name, lines):
    """A function of exactly `lines` lines."""
    return "int %s() {\n" % name + "  ++x;\n" * (lines - 2) + "}\n"


# A small tree with one of each finding, and things that must not be findings.
SYNTHETIC_TREE = {
    "worldmodel/a.h": '#pragma once\n#include "planning/motion/m.h"\n#include <Eigen/Core>\n',
    "worldmodel/robot/r.h": '#include "worldmodel/a.h"\n',
    "worldmodel/a.cc": '#include "a.h"\n#include "robot/r.h"\n' + long_function("Ok", 150),
    "planning/motion/m.h": '#include "worldmodel/a.h"\n#include <ompl/base/State.h>\n',
    "planning/motion/m.cc": ('#include <ompl/geometric/SimpleSetup.h>\n'
                             '#include <pcl/point_types.h>\n'
                             '// #include "apps/cli.h"\n'
                             '/*\n#include "apps/cli.h"\n*/\n'),
    "planning/hpn/h.h": '#include <BulletCollision/btBulletCollisionCommon.h>\n',
    "segmentation/s.cc": long_function("TooLong", 151),
    "segmentation/big.h": "// line\n" * 801,
    "drivers/ros/r.h": '#include <ros/ros.h>\n#include "apps/cli.h"\n',
    "apps/cli.h": '#include "drivers/ros/r.h"\n',
    "newlib/x.cc": "int X() { return 1; }\n",
    "tests/t_test.cc": '#include "apps/cli.h"\n#include <pcl/pcl_base.h>\n' +
                       long_function("LongTest", 400),
    "bench/b.h": '#include <opencv2/core.hpp>\n',
    "build/gen.cc": long_function("Generated", 400),
    "pipeline/CMakeLists.txt": ("add_library(pipe p.cc)\n"
                                "add_library(pickplace::pipe ALIAS pipe)\n"
                                "target_link_libraries(pipe PUBLIC pickplace::drv yaml-cpp)\n"),
    "drivers/CMakeLists.txt": "add_library(drv d.cc)\nadd_library(pickplace::drv ALIAS drv)\n",
}
SYNTHETIC_EXPECTED = [
    ("an over-long function", "segmentation/s.cc:1: TooLong is 151 lines"),
    ("an over-long file", "segmentation/big.h: file has 801 lines"),
    ("an include against the table", 'worldmodel/a.h:2: includes "planning/motion/m.h": '
                                     "worldmodel may not use planning/motion"),
    ("an include of apps", 'drivers/ros/r.h:2: includes "apps/cli.h": '
                           "drivers/ros may not use apps"),
    ("a link against the table", "pipeline/CMakeLists.txt:3: pipe links pickplace::drv: "
                                 "pipeline may not use drivers"),
    ("a folder outside the table", "newlib/x.cc: not in a folder of the layer table"),
    ("a folder cycle", "cycle between folders: planning/motion <-> worldmodel"),
    ("a cycle through apps", "cycle between folders: apps <-> drivers/ros"),
    ("OMPL in a header", "planning/motion/m.h:2: header includes <ompl/base/State.h>"),
    ("Bullet in a header", "planning/hpn/h.h:1: header includes "
                           "<BulletCollision/btBulletCollisionCommon.h>"),
]


def check_synthetic_tree():
    import tempfile
    with tempfile.TemporaryDirectory() as root:
        for rel, text in SYNTHETIC_TREE.items():
            path = os.path.join(root, rel)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w") as f:
                f.write(text)
        findings, _, _ = check(root)
    return [f for key in sorted(findings) for f in findings[key]]


def run_self_test():
    passed = 0
    failed = 0

    def expect(label, ok, detail=""):
        nonlocal passed, failed
        if ok:
            passed += 1
        else:
            failed += 1
            print("FAIL %s %s" % (label, detail))

    for label, code, want in SELF_TESTS:
        try:
            got = scan_functions(lex(code)[0])
        except (LexError, ParseError) as e:
            expect(label, False, "raised %s" % e)
            continue
        expect(label, got == want, "got %r want %r" % (got, want))
    # Lexer details.
    tokens, directives = lex('#include "a/b.h"  // x\n#include <pcl/point_types.h>\nint x;\n')
    expect("includes parsed", includes_of(directives) == [
        (1, '"', "a/b.h"), (2, "<", "pcl/point_types.h")], repr(directives))
    expect("directives are not tokens", [t.text for t in tokens] == ["int", "x", ";"])
    expect("a block comment keeps line numbers",
           lex("/* a\nb\n*/ int y;")[0][0].line == 3)
    expect("an unbalanced file is a parse error", raises(lambda: scan_functions(
        lex("void F() {\n")[0]), ParseError))
    # Layers.
    expect("layer of a file", layer_of("drivers/ros/bag_reader.h") == "drivers/ros" and
           layer_of("drivers/sim/raycaster.cc") == "drivers" and
           layer_of("worldmodel/robot/pr2_arm.h") == "worldmodel" and
           layer_of("planning/domain.cc") is None)
    expect("the layer table has no cycle", find_cycles(LAYERS) == [], repr(find_cycles(LAYERS)))
    expect("layers name only layers", all(d in LAYERS for deps in LAYERS.values()
                                          for d in deps))
    expect("a cycle is found", find_cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) ==
           [["a", "b", "c"]])
    cmds = cmake_commands("add_library(x a.cc) # target_link_libraries(y z)\n"
                          "target_link_libraries(x PUBLIC\n  pickplace::w)\n")
    expect("cmake commands", cmds == [("add_library", ["x", "a.cc"], 1),
                                      ("target_link_libraries", ["x", "PUBLIC", "pickplace::w"],
                                       2)], repr(cmds))
    tree_findings = check_synthetic_tree()
    for label, want in SYNTHETIC_EXPECTED:
        expect(label, any(want in f for f in tree_findings), "not among %r" % tree_findings)
    expect("synthetic tree: nothing else", len(tree_findings) == len(SYNTHETIC_EXPECTED),
           "\n  ".join([""] + tree_findings))
    print("check_structure self-test: %d passed, %d failed" % (passed, failed))
    return 0 if failed == 0 else 1


def raises(fn, exc):
    try:
        fn()
    except exc:
        return True
    return False


# ---------------------------------------------------------------------------------------------

def main(argv):
    default_root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--root", default=default_root, metavar="DIR",
                        help="the source tree to check (default: %(default)s)")
    parser.add_argument("--self-test", action="store_true",
                        help="run the scanner's own tests on embedded snippets and exit")
    parser.add_argument("--list-functions", type=int, metavar="N",
                        help="only print every function of at least N lines, longest first")
    args = parser.parse_args(argv)
    if args.self_test:
        return run_self_test()
    root = os.path.abspath(args.root)
    if not os.path.isdir(root):
        parser.error("no such folder: %s" % root)
    if args.list_functions is not None:
        rows = []
        for rel in project_files(root, SOURCE_SUFFIXES):
            try:
                for start, end, name in scan_functions(lex(read_text(root, rel))[0]):
                    if end - start + 1 >= args.list_functions:
                        rows.append((end - start + 1, rel, start, name))
            except (LexError, ParseError) as e:
                print("%s: cannot scan: %s" % (rel, e))
        for length, rel, start, name in sorted(rows, key=lambda r: (-r[0], r[1], r[2])):
            print("%5d  %s:%d %s" % (length, rel, start, name))
        return 0
    findings, summary, _ = check(root)
    titles = {
        "size": "functions over %d lines, files over %d lines" % (MAX_FUNCTION_LINES,
                                                                  MAX_FILE_LINES),
        "layers": "includes and links the layer table (LAYERS in %s) does not allow" %
                  os.path.relpath(os.path.abspath(__file__), root),
        "headers": "PCL/OpenCV/OMPL/Bullet headers included from a header",
        "parse": "files the scanner could not read",
    }
    total = 0
    for key in ("parse", "size", "layers", "headers"):
        if findings[key]:
            print("%s (%d):" % (titles[key], len(findings[key])))
            for f in findings[key]:
                print("  " + f)
            total += len(findings[key])
    if total:
        print("check_structure: %d findings in %s (%s)" % (total, root, summary))
        return 1
    print("check_structure: ok (%s)" % summary)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
