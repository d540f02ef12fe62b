<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>io.poise.Poise</id>
  <name>Poise</name>
  <summary>Stable object placement planning with physics-guided diffusion</summary>
  <metadata_license>CC0-1.0</metadata_license>
  <project_license>MIT</project_license>
  <description>
    <p>Build or import multi-object scenes, see where a scene can take load, generate training data with an
    expert planner, train a diffusion model and step through guided denoising.</p>
  </description>
  <launchable type="desktop-id">poise.desktop</launchable>
</component>
