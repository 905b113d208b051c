-- pandoc filter of the man pages (docs/CMakeLists.txt): a page's first level-1 heading
-- ("# dgconvert(1)", "# dgraster — ...") is dropped, the title comes from -M title=TOOL; the
-- other headings move up a level, so "## NAME" becomes the man section NAME.
local first = true
function Header(h)
  if h.level == 1 and first then
    first = false
    return {}
  end
  if h.level > 1 then
    h.level = h.level - 1
  end
  return h
end
