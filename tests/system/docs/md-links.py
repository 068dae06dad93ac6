#!/usr/bin/env python3
"""Checks the links of gripd's Markdown files, offline.

For every .md file under the source tree (not build/ or .git/):
  - each inline link or image [text](target), and each reference definition
    [id]: target, outside code: a relative target must exist (relative to the
    file); a #fragment must be a heading of the target file (GitHub's anchor
    of it: lower case, punctuation dropped, blanks to '-', '-1', '-2' for
    repeats) or an explicit <a id=...>/<a name=...>; http(s) and mailto
    targets are not fetched;
  - each mention of a Markdown file by name (foo.md, docs/foo.md, in code
    spans or plain text) must name a file of the project: relative to the
    file, to the top of the tree, or the same name elsewhere in the tree;
    or a file of the project's shared folder beside the clone (--shared:
    shared/notes/... by name, shared/... and ../shared/... by path).
Usage: md-links.py --source DIR [--shared DIR] [FILE.md...]
  (default: every .md file under DIR but under tests/, whose .md files are
  test inputs and fragments of generated reports: their links resolve where
  they are included, e.g. tests/sim/accuracy/closing.md in docs/accuracy/)
"""
import argparse
import os
import re
import sys
import unicodedata

LINK = re.compile(r'!?\[((?:[^\[\]]|\[[^\]]*\])*)\]\(\s*<?([^()\s>]*(?:\([^()]*\)[^()\s>]*)*)>?(?:\s+"[^"]*")?\s*\)')
REFDEF = re.compile(r'^\s{0,3}\[([^\]]+)\]:\s*<?(\S+?)>?(?:\s+.*)?$')
HEADING = re.compile(r'^(#{1,6})\s+(.*?)\s*#*\s*$')
ANCHOR = re.compile(r'<a\s+(?:id|name)="([^"]+)"')
MENTION = re.compile(r'(?<![\w./-])((?:\.\./|\./)?(?:[\w.-]+/)*[\w.-]+\.md)(?![\w/])')
FENCE = re.compile(r'^\s*(```|~~~)')


def slug(text):
    """GitHub's anchor of a heading."""
    text = re.sub(r'!?\[([^\]]*)\]\([^)]*\)', r'\1', text)  # links: their text
    text = re.sub(r'<[^>]+>', '', text)
    text = text.replace('`', '').replace('*', '').strip().lower()
    out = []
    for ch in text:
        cat = unicodedata.category(ch)
        if ch in ' -':
            out.append('-' if ch == ' ' else ch)
        elif ch == '_' or cat[0] in 'LN' or cat == 'Mn':
            out.append(ch)
    return ''.join(out)


def split(path):
    """The file's lines outside fenced code, and its anchors."""
    with open(path, encoding='utf-8') as f:
        lines = f.read().split('\n')
    prose, anchors, seen, fence = [], set(), {}, None
    for n, line in enumerate(lines, 1):
        m = FENCE.match(line)
        if m:
            if fence is None:
                fence = m.group(1)
            elif line.strip().startswith(fence):
                fence = None
            continue
        if fence is not None or line.startswith('    ') or line.startswith('\t'):
            continue
        prose.append((n, line))
        h = HEADING.match(line)
        if h:
            s = slug(h.group(2))
            k = seen.get(s, 0)
            seen[s] = k + 1
            anchors.add(s if k == 0 else '%s-%d' % (s, k))
        anchors.update(ANCHOR.findall(line))
    return prose, anchors


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--source', required=True)
    ap.add_argument('--shared', default='')
    ap.add_argument('files', nargs='*')
    a = ap.parse_args()
    top = os.path.abspath(a.source)
    files = [os.path.abspath(f) for f in a.files]
    every = []
    for d, dirs, names in os.walk(top):
        dirs[:] = [x for x in dirs if x not in ('build', '.git') and not x.startswith('build-')]
        every += [os.path.join(d, n) for n in names if n.endswith('.md')]
    if not files:
        files = sorted(f for f in every if not os.path.relpath(f, top).startswith('tests' + os.sep))
    basenames = {os.path.basename(f) for f in every}
    cache = {}

    def anchors_of(path):
        if path not in cache:
            cache[path] = split(path)[1]
        return cache[path]

    fails = links = mentions = 0
    for md in files:
        rel = os.path.relpath(md, top)
        prose, _ = split(md)
        prose_blank = {k: not t.strip() for k, t in prose}
        here = os.path.dirname(md)
        prev_n = None
        for n, line in prose:
            targets = [m.group(2) for m in LINK.finditer(line)]
            # a reference definition cannot interrupt a paragraph
            starts = prev_n is None or prev_n != n - 1 or prose_blank.get(n - 1, False)
            prev_n = n
            r = REFDEF.match(line) if starts else None
            if r:
                targets.append(r.group(2))
            for t in targets:
                if re.match(r'^[a-z][a-z0-9+.-]*:', t, re.I):
                    continue  # http:, https:, mailto: ... not fetched
                links += 1
                path, _, frag = t.partition('#')
                dest = md if path == '' else os.path.normpath(os.path.join(here, path))
                if not os.path.exists(dest):
                    print('md-links: FAIL: %s:%d: link to %s: no such file' % (rel, n, t))
                    fails += 1
                    continue
                if frag and dest.endswith('.md') and frag not in anchors_of(dest):
                    print('md-links: FAIL: %s:%d: link to %s: no heading with the anchor #%s in %s'
                          % (rel, n, t, frag, os.path.relpath(dest, top)))
                    fails += 1
            # mentions of .md files, links' targets taken out
            text = LINK.sub(lambda m: m.group(1), line)
            if r:
                text = ''
            for m in MENTION.finditer(text):
                name = m.group(1)
                mentions += 1
                cands = [os.path.join(here, name), os.path.join(top, name)]
                sh = re.sub(r'^(\.\./)?shared/', '', name)
                if a.shared:
                    cands.append(os.path.join(a.shared, sh))
                    if '/' not in name:
                        cands.append(os.path.join(a.shared, 'notes', name))
                ok = any(os.path.exists(c) for c in cands)
                if not ok and '/' not in name and name in basenames:
                    ok = True
                if not ok:
                    print('md-links: FAIL: %s:%d: names %s, which is not a file of the project%s'
                          % (rel, n, name, ' or of the shared folder' if sh != name else ''))
                    fails += 1
    print('md-links: %d files, %d links, %d mentions of .md files checked, %d broken'
          % (len(files), links, mentions, fails))
    if fails:
        print('md-links: FAILED')
        return 1
    print('md-links: PASS')
    return 0


if __name__ == '__main__':
    sys.exit(main())
