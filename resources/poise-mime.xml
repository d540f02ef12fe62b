<?xml version="1.0" encoding="UTF-8"?>
<!-- Poise's file types for shared-mime-info: scenes and objects are JSON files named *.poise.json or
     *.poise-object.json; a file whose name gives no type is recognised by its "format" member (a *.json
     name stays application/json: the glob decides before the content). -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-poise-scene">
    <comment>Poise scene</comment>
    <sub-class-of type="application/json"/>
    <generic-icon name="poise"/>
    <glob pattern="*.poise.json" weight="60"/>
    <magic priority="60">
      <match type="string" value="&quot;format&quot;: &quot;poise-scene&quot;" offset="0:512"/>
    </magic>
  </mime-type>
  <mime-type type="application/x-poise-object">
    <comment>Poise object</comment>
    <sub-class-of type="application/json"/>
    <generic-icon name="poise"/>
    <glob pattern="*.poise-object.json" weight="60"/>
    <magic priority="60">
      <match type="string" value="&quot;format&quot;: &quot;poise-object&quot;" offset="0:512"/>
    </magic>
  </mime-type>
</mime-info>
