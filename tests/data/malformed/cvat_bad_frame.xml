<?xml version="1.0" encoding="utf-8"?>
<annotations>
  <version>1.1</version>
  <track id="7" label="tie_corner">
    <box frame="x" outside="0" keyframe="1" xtl="0" ytl="0" xbr="1" ybr="1"></box>
    <box frame="-4" outside="0" keyframe="1" xtl="0" ytl="0" xbr="1" ybr="1"></box>
    <box frame="2" outside="1" keyframe="1" xtl="0" ytl="0" xbr="1" ybr="1"></box>
    <box frame="5" outside="0" keyframe="1" xtl="0" ytl="0" xbr="1" ybr="1"></box>
  </track>
</annotations>
