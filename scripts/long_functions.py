#!/usr/bin/env python3
"""The non-test functions over 80 lines (issue: "no non-test function over ~80 lines without a
reason written above it"), longest first, and their count.

    python3 scripts/long_functions.py

A function is counted from its `fn` line to its closing brace (braces matched per line, so a
brace inside a string or comment can miscount by a line or two); test modules (`#[cfg(test)]
mod`), `tests/`, `benches/` and `*_tests.rs` files are left out. Informational: it exits 0.
"""
import re,os,sys
res=[]
for root,_,files in os.walk('crates'):
    for f in files:
        if not f.endswith('.rs'): continue
        p=os.path.join(root,f)
        if '/tests/' in p or '/benches/' in p or f.endswith('_tests.rs') or f=='tests.rs': continue
        lines=open(p).read().split('\n')
        # cut at #[cfg(test)] mod
        cut=len(lines)
        for i,l in enumerate(lines):
            if re.match(r'\s*#\[cfg\(test\)\]',l) and i+1<len(lines) and re.match(r'\s*(pub(\(\w+\))?\s+)?mod\s',lines[i+1]): cut=i;break
        i=0
        while i<cut:
            m=re.match(r'\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?fn\s+(\w+)',lines[i])
            if m:
                # find opening brace
                j=i; depth=0; started=False
                while j<cut:
                    for ch in lines[j]:
                        if ch=='{': depth+=1; started=True
                        elif ch=='}': depth-=1
                    if started and depth==0: break
                    if not started and lines[j].rstrip().endswith(';'): break
                    j+=1
                n=j-i+1
                if started and n>80: res.append((n,p,m.group(5),i+1))
                i=j+1 if started else i+1
            else: i+=1
for r in sorted(res, reverse=True):
    print(*r)
print(len(res), "functions over 80 lines")
