#!/usr/bin/env python3
"""Every citation of a Markdown file in the tree resolves to a file and a heading of the tree.

    check_citations.py SOURCE_DIR

Scans every tracked file (`git ls-files`; every file under SOURCE_DIR when it is not a git
checkout) for mentions of Markdown files. Each one must name a file of the tree, so nothing cites
notes that live outside the checkout. Citations by section, in the forms the code uses,

    docs/model/paper-2022.md section 7          docs/model/cf2-firmware.md sections 4 and 11
    docs/model/paper-2022.md 5.2-5.4            docs/model/cf2-firmware.md 6.1 step 3, 6.2
    docs/model/cf2-firmware.md §4.2             README.md "Architecture", README "Speed"

must also name a heading of that file. A citation may wrap onto the next line (comment markers
there are skipped). The cited file is looked up at the tree's root, then beside the citing file;
a numbered section must exist as a heading that starts with that number (`## 7. Trajectories`,
`### 5.1 ...`), a quoted one as a heading that starts with that text. Prints file:line and the
reason for each broken citation and exits 1 if there is any, 0 otherwise; 2 on bad usage.
"""
import os
import re
import subprocess
import sys

# a Markdown file name, optionally with a path, not part of a longer word or path; or a README
# without its extension when a quoted heading follows (README "Speed"). A leading shell or CMake
# variable ("$SRC/docs/log-format.md", "${CMAKE_SOURCE_DIR}/README.md") stands for the root.
MD_FILE = re.compile(
    r"(?<![\w./$}-])(?:\$\{?\w+\}?/)?"
    r"((?:[\w.-]+/)*(?:[\w.-]+\.md|README(?=[`']?\s+\")))(?![\w/])"
)
NUMBER = r"§?\s*\d+(?:\.\d+)*"
# numbers joined by ",", "and", "-" or "to", each optionally followed by "step N" (a step of
# that section's list, not a section of its own)
NUMBER_LIST = re.compile(
    r"(%s(?:\s+step\s+\d+)?(?:\s*(?:,|and|-|–|to)\s*%s(?:\s+step\s+\d+)?)*)" % (NUMBER, NUMBER)
)
SECTION_WORD = re.compile(r"[`'\"]?\s*(?:sections?\s+|§\s*)", re.IGNORECASE)
BARE_NUMBER = re.compile(r"[`'\"]?\s+(?=§|\d)")
QUOTED = re.compile(r"[`']?\s+\"([^\"]+)\"")
HEADING = re.compile(r"^#{1,6}\s+(.*?)\s*#*\s*$")
HEADING_NUMBER = re.compile(r"^§?\s*(\d+(?:\.\d+)*)(?:[.):]|\s|$)")
COMMENT_LEADER = re.compile(r"^\s*(?:\*+|#+|//+|--|;+|<!--)?\s*")
SKIP_DIRS = {".git", "build", "build-asan"}


def tracked_files(root):
    try:
        out = subprocess.run(
            ["git", "-C", root, "ls-files", "-z"],
            check=True,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
        ).stdout
        files = [f for f in out.decode("utf-8", "replace").split("\0") if f]
        if files:
            return files
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for top, dirs, names in os.walk(root):
        dirs[:] = [d for d in dirs if d not in SKIP_DIRS and not d.startswith("build")]
        for name in names:
            files.append(os.path.relpath(os.path.join(top, name), root))
    return files


def read_text(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        return None
    if b"\0" in data:
        return None  # binary
    return data.decode("utf-8", "replace")


def headings(text):
    """(section numbers, heading texts lower-cased) of a Markdown file, outside code fences."""
    numbers, titles = set(), []
    fenced = False
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        m = None if fenced else HEADING.match(line)
        if not m:
            continue
        title = m.group(1)
        titles.append(title.lower())
        n = HEADING_NUMBER.match(title)
        if n:
            numbers.add(n.group(1))
    return numbers, titles


def cited_numbers(number_list):
    """The section numbers of a list such as '5.2-5.4', '6.1 step 3, 6.2' or '4 and 11'."""
    text = re.sub(r"\s+step\s+\d+", "", number_list)
    return re.findall(r"\d+(?:\.\d+)*", text)


def citations(text):
    """(line number, cited file, [section numbers], quoted heading or None) for each mention of a
    Markdown file; a mention without a section has no numbers and no heading."""
    lines = text.splitlines()
    for index, line in enumerate(lines):
        for m in MD_FILE.finditer(line):
            rest = line[m.end():]
            if rest.strip() in ("", "`", "'", '"') and index + 1 < len(lines):
                # the citation may go on in the next line, after its comment markers
                rest = rest.rstrip() + " " + COMMENT_LEADER.sub("", lines[index + 1], count=1)
            lead = SECTION_WORD.match(rest) or BARE_NUMBER.match(rest)
            if lead:
                numbers = NUMBER_LIST.match(rest, lead.end())
                if numbers:
                    yield index + 1, m.group(1), cited_numbers(numbers.group(1)), None
                    continue
            quoted = QUOTED.match(rest)
            yield index + 1, m.group(1), [], quoted.group(1) if quoted else None


def resolve(citing, cited, known):
    """The tree's file a citation names, or None. Only files of the tree count: a path that
    climbs out of the checkout does not resolve, even where it exists on this machine."""
    if cited.endswith("README"):
        cited += ".md"
    for candidate in (cited, os.path.join(os.path.dirname(citing), cited)):
        candidate = os.path.normpath(candidate)
        if candidate in known:
            return candidate
    return None


def main(argv):
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        print("usage: check_citations.py SOURCE_DIR", file=sys.stderr)
        return 2
    root = argv[1]
    files = tracked_files(root)
    # a tracked file deleted from the work tree is not there for a reader either
    known = set(os.path.normpath(f) for f in files if os.path.isfile(os.path.join(root, f)))
    cache = {}
    problems = []
    count = 0
    for citing in sorted(files):
        text = read_text(os.path.join(root, citing))
        if text is None:
            continue
        for line, cited, numbers, quoted in citations(text):
            count += 1
            where = "%s:%d" % (citing, line)
            target = resolve(citing, cited, known)
            if target is None:
                problems.append("%s: cites %s, which is not a file of the tree" % (where, cited))
                continue
            if target not in cache:
                cache[target] = headings(read_text(os.path.join(root, target)) or "")
            have_numbers, titles = cache[target]
            for n in numbers:
                if n not in have_numbers:
                    problems.append(
                        "%s: cites %s section %s, but %s has no heading numbered %s"
                        % (where, cited, n, target, n)
                    )
            if quoted is not None and not any(t.startswith(quoted.lower()) for t in titles):
                problems.append(
                    '%s: cites %s "%s", but %s has no heading starting with "%s"'
                    % (where, cited, quoted, target, quoted)
                )
    for p in problems:
        print(p)
    if problems:
        print("%d broken citation(s) among %d" % (len(problems), count))
        return 1
    print("%d citations checked, all resolve" % count)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
