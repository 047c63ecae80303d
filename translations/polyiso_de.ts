<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="de_DE">
<context>
    <name>HistogramSlider</name>
    <message>
        <source>Isovalue: drag to move the isosurface (re-renders live, no rebuild)</source>
        <translation>Isowert: Ziehen verschiebt die Isofläche (sofortiges Neuzeichnen, ohne Neuaufbau des Rasters)</translation>
    </message>
    <message>
        <source>Isovalue</source>
        <translation>Isowert</translation>
    </message>
</context>
<context>
    <name>MainWindow</name>
    <message>
        <source>PolyIso</source>
        <translation>PolyIso</translation>
    </message>
    <message>
        <source>Controls</source>
        <translation>Steuerung</translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation>Abbrechen</translation>
    </message>
    <message>
        <source>Scene</source>
        <translation>Szene</translation>
    </message>
    <message>
        <source>Build cancelled; the previous scene stays.</source>
        <translation>Erstellung abgebrochen; die vorherige Szene bleibt erhalten.</translation>
    </message>
    <message>
        <source>Cannot open data</source>
        <translation>Daten können nicht geöffnet werden</translation>
    </message>
    <message>
        <source>X</source>
        <translation>X</translation>
    </message>
    <message>
        <source>Y</source>
        <translation>Y</translation>
    </message>
    <message>
        <source>Z</source>
        <translation>Z</translation>
    </message>
    <message>
        <source>&amp;File</source>
        <translation>&amp;Datei</translation>
    </message>
    <message>
        <source>&amp;Open...</source>
        <translation>Ö&amp;ffnen...</translation>
    </message>
    <message>
        <source>Open &amp;raw volume...</source>
        <translation>&amp;Rohvolumen öffnen...</translation>
    </message>
    <message>
        <source>Open &amp;recent</source>
        <translation>&amp;Zuletzt geöffnet</translation>
    </message>
    <message>
        <source>Open &amp;scene...</source>
        <translation>&amp;Szene öffnen...</translation>
    </message>
    <message>
        <source>Ctrl+Shift+O</source>
        <translation>Ctrl+Shift+O</translation>
    </message>
    <message>
        <source>Sa&amp;ve scene...</source>
        <translation>Szene s&amp;peichern...</translation>
    </message>
    <message>
        <source>Save screens&amp;hot...</source>
        <translation>Bildschirmfoto speic&amp;hern...</translation>
    </message>
    <message>
        <source>Ctrl+Shift+S</source>
        <translation>Ctrl+Shift+S</translation>
    </message>
    <message>
        <source>&amp;Quit</source>
        <translation>&amp;Beenden</translation>
    </message>
    <message>
        <source>F&amp;ield</source>
        <translation>&amp;Feld</translation>
    </message>
    <message>
        <source>Hydrogen 3d orbital</source>
        <translation>Wasserstoff-3d-Orbital</translation>
    </message>
    <message>
        <source>Marschner-Lobb</source>
        <translation>Marschner-Lobb</translation>
    </message>
    <message>
        <source>Tangle cube</source>
        <translation>Tangle-Würfel</translation>
    </message>
    <message>
        <source>Torus</source>
        <translation>Torus</translation>
    </message>
    <message>
        <source>Sphere</source>
        <translation>Kugel</translation>
    </message>
    <message>
        <source>Thin shell</source>
        <translation>Dünne Kugelschale</translation>
    </message>
    <message>
        <source>&amp;Expression...</source>
        <translation>&amp;Ausdruck...</translation>
    </message>
    <message>
        <source>Ctrl+E</source>
        <translation>Ctrl+E</translation>
    </message>
    <message>
        <source>&amp;Default scene</source>
        <translation>&amp;Standardszene</translation>
    </message>
    <message>
        <source>&amp;View</source>
        <translation>&amp;Ansicht</translation>
    </message>
    <message>
        <source>&amp;Reset view</source>
        <translation>Ansicht zu&amp;rücksetzen</translation>
    </message>
    <message>
        <source>R</source>
        <translation>R</translation>
    </message>
    <message>
        <source>View along &amp;X</source>
        <translation>Blick entlang &amp;X</translation>
    </message>
    <message>
        <source>View along &amp;Y</source>
        <translation>Blick entlang &amp;Y</translation>
    </message>
    <message>
        <source>View along &amp;Z</source>
        <translation>Blick entlang &amp;Z</translation>
    </message>
    <message>
        <source>&amp;Orthographic projection</source>
        <translation>&amp;Orthografische Projektion</translation>
    </message>
    <message>
        <source>O</source>
        <translation>O</translation>
    </message>
    <message>
        <source>Show &amp;slice</source>
        <translation>&amp;Schnitt anzeigen</translation>
    </message>
    <message>
        <source>S</source>
        <translation>S</translation>
    </message>
    <message>
        <source>&amp;Cancel build</source>
        <translation>Erstellung a&amp;bbrechen</translation>
    </message>
    <message>
        <source>&amp;Settings</source>
        <translation>&amp;Einstellungen</translation>
    </message>
    <message>
        <source>&amp;Language</source>
        <translation>&amp;Sprache</translation>
    </message>
    <message>
        <source>System default</source>
        <translation>Systemstandard</translation>
    </message>
    <message>
        <source>&amp;Help</source>
        <translation>&amp;Hilfe</translation>
    </message>
    <message>
        <source>&amp;Keyboard shortcuts</source>
        <translation>&amp;Tastenkürzel</translation>
    </message>
    <message>
        <source>Keyboard shortcuts</source>
        <translation>Tastenkürzel</translation>
    </message>
    <message>
        <source>&amp;About PolyIso</source>
        <translation>Ü&amp;ber PolyIso</translation>
    </message>
    <message>
        <source>About PolyIso</source>
        <translation>Über PolyIso</translation>
    </message>
    <message>
        <source>&lt;b&gt;PolyIso&lt;/b&gt; renders isosurfaces of smooth fields by ray casting a quadratic B-spline coefficient grid on the GPU, without building a mesh.</source>
        <translation>&lt;b&gt;PolyIso&lt;/b&gt; stellt Isoflächen glatter Felder dar, indem es ein Koeffizientenraster quadratischer B-Splines per Raycasting auf der GPU auswertet, ohne ein Netz zu erzeugen.</translation>
    </message>
    <message>
        <source>PolyIso — %1</source>
        <translation>PolyIso — %1</translation>
    </message>
    <message>
        <source>Default scene</source>
        <translation>Standardszene</translation>
    </message>
    <message>
        <source>not a PolyIso scene (missing &quot;format&quot;: &quot;polyiso-scene&quot;)</source>
        <translation>keine PolyIso-Szene (&quot;format&quot;: &quot;polyiso-scene&quot; fehlt)</translation>
    </message>
    <message>
        <source>the scene names no data source</source>
        <translation>die Szene gibt keine Datenquelle an</translation>
    </message>
    <message>
        <source>Cannot read scene &apos;%1&apos;: %2</source>
        <translation>Szene „%1“ kann nicht gelesen werden: %2</translation>
    </message>
    <message>
        <source>Scene &apos;%1&apos; is not valid JSON: %2</source>
        <translation>Szene „%1“ ist kein gültiges JSON: %2</translation>
    </message>
    <message>
        <source>Scene &apos;%1&apos;: %2</source>
        <translation>Szene „%1“: %2</translation>
    </message>
    <message>
        <source>Cannot write scene &apos;%1&apos;: %2</source>
        <translation>Szene „%1“ kann nicht geschrieben werden: %2</translation>
    </message>
    <message>
        <source>Cannot write &apos;%1&apos;</source>
        <translation>„%1“ kann nicht geschrieben werden</translation>
    </message>
    <message>
        <source>Open data</source>
        <translation>Daten öffnen</translation>
    </message>
    <message>
        <source>Open raw volume</source>
        <translation>Rohvolumen öffnen</translation>
    </message>
    <message>
        <source>Expression field</source>
        <translation>Feld aus Ausdruck</translation>
    </message>
    <message>
        <source>f(x, y, z) =   (optionally @xmin,ymin,zmin,xmax,ymax,zmax)</source>
        <translation>f(x, y, z) =   (optional @xmin,ymin,zmin,xmax,ymax,zmax)</translation>
    </message>
    <message>
        <source>Open scene</source>
        <translation>Szene öffnen</translation>
    </message>
    <message>
        <source>PolyIso scenes (*.json)</source>
        <translation>PolyIso-Szenen (*.json)</translation>
    </message>
    <message>
        <source>Save scene</source>
        <translation>Szene speichern</translation>
    </message>
    <message>
        <source>Screenshot</source>
        <translation>Bildschirmfoto</translation>
    </message>
    <message>
        <source>Image size (width x height):</source>
        <translation>Bildgröße (Breite x Höhe):</translation>
    </message>
    <message>
        <source>&apos;%1&apos; is not a size like 1920x1080</source>
        <translation>„%1“ ist keine Größenangabe der Form 1920x1080</translation>
    </message>
    <message>
        <source>Save screenshot</source>
        <translation>Bildschirmfoto speichern</translation>
    </message>
    <message>
        <source>PNG images (*.png)</source>
        <translation>PNG-Bilder (*.png)</translation>
    </message>
    <message>
        <source>The language changes when PolyIso starts next time.</source>
        <translation>Die Sprache wird beim nächsten Start von PolyIso umgestellt.</translation>
    </message>
    <message>
        <source>Left drag: orbit    Right/middle drag or Shift+drag: pan    Wheel: zoom
R: reset view    X/Y/Z: view along an axis (Shift: from the other side)
O: orthographic/perspective    S: slice    +/-: zoom    arrows: orbit
Esc: cancel the build    %1: open    %2: open scene    %3: save scene
%4: screenshot    %5: expression field</source>
        <translation>Linke Maustaste ziehen: Drehen    Rechte/mittlere Maustaste oder Shift+Ziehen: Verschieben    Mausrad: Zoomen
R: Ansicht zurücksetzen    X/Y/Z: Blick entlang einer Achse (Shift: von der Gegenseite)
O: orthografisch/perspektivisch    S: Schnitt    +/-: Zoomen    Pfeiltasten: Drehen
Esc: Erstellung abbrechen    %1: Öffnen    %2: Szene öffnen    %3: Szene speichern
%4: Bildschirmfoto    %5: Ausdrucksfeld</translation>
    </message>
    <message>
        <source>Sparse &amp;bricks</source>
        <translation>Dünnbesetzte &amp;Blöcke</translation>
    </message>
    <message>
        <source>Keep only the bricks the isovalues, the iso range and the slice need on the GPU (Exact mode; the paper&apos;s march draws the dense grid)</source>
        <translation>Nur die Blöcke auf der GPU halten, die die Isowerte, der Isobereich und der Schnitt brauchen (Modus Exakt; Paper-Marching zeichnet das volle Raster)</translation>
    </message>
    <message>
        <source>&amp;Reconstruction</source>
        <translation>&amp;Rekonstruktion</translation>
    </message>
    <message>
        <source>&amp;Auto (smooth masks and label maps)</source>
        <translation>&amp;Automatisch (Masken und Label-Karten glätten)</translation>
    </message>
    <message>
        <source>&amp;Interpolate (exact at the samples)</source>
        <translation>&amp;Interpolieren (exakt an den Abtastwerten)</translation>
    </message>
    <message>
        <source>A&amp;pproximate (B-spline approximation)</source>
        <translation>A&amp;pproximieren (B-Spline-Approximation)</translation>
    </message>
    <message>
        <source>&amp;Smooth (Gaussian, shapes kept)</source>
        <translation>&amp;Glätten (Gauß, Formen bleiben erhalten)</translation>
    </message>
    <message>
        <source>&amp;Labels (smooth, voxels kept on their side)</source>
        <translation>&amp;Labels (glatt, Voxel bleiben auf ihrer Seite)</translation>
    </message>
    <message>
        <source>S&amp;moothing...</source>
        <translation>Glättungs&amp;stärke...</translation>
    </message>
    <message>
        <source>Smoothing</source>
        <translation>Glättung</translation>
    </message>
    <message>
        <source>Smoothing of the Smooth reconstruction (voxels):</source>
        <translation>Glättung der Rekonstruktion „Glätten“ (Voxel):</translation>
    </message>
    <message>
        <source>Open &amp;folder (DICOM series, TIFF stack)...</source>
        <translation>&amp;Ordner öffnen (DICOM-Serie, TIFF-Stapel)...</translation>
    </message>
    <message>
        <source>Open folder</source>
        <translation>Ordner öffnen</translation>
    </message>
    <message>
        <source>&amp;Export surface...</source>
        <translation>Oberfläche &amp;exportieren...</translation>
    </message>
    <message>
        <source>Export surface</source>
        <translation>Oberfläche exportieren</translation>
    </message>
    <message>
        <source>Meshes (*.ply *.obj *.stl);;PLY with normals (*.ply);;OBJ (*.obj);;STL (*.stl)</source>
        <translation>Netze (*.ply *.obj *.stl);;PLY mit Normalen (*.ply);;OBJ (*.obj);;STL (*.stl)</translation>
    </message>
    <message>
        <source>Exporting the surface at %1...</source>
        <translation>Die Oberfläche bei %1 wird exportiert...</translation>
    </message>
    <message>
        <source>Exported %1: %2 vertices, %3 triangles.</source>
        <translation>%1 exportiert: %2 Eckpunkte, %3 Dreiecke.</translation>
    </message>
    <message>
        <source>Export cancelled; no file was written.</source>
        <translation>Export abgebrochen; es wurde keine Datei geschrieben.</translation>
    </message>
    <message>
        <source>All supported (*.nrrd *.nhdr *.nii *.nii.gz *.mhd *.mha *.vdb *.mrc *.map *.ccp4 *.cube *.raw *.dcm *.tif *.tiff *.vti *.vtk *.xyz *.pwn *.ply *.csv *.txt *.pts);;Volumes (*.nrrd *.nhdr *.nii *.nii.gz *.mhd *.mha *.mrc *.map *.ccp4 *.cube *.raw *.dcm *.tif *.tiff *.vti *.vtk);;OpenVDB (*.vdb);;Point sets (*.xyz *.pwn *.ply *.csv *.txt *.pts);;All files (*)</source>
        <translation>Alle unterstützten Dateien (*.nrrd *.nhdr *.nii *.nii.gz *.mhd *.mha *.vdb *.mrc *.map *.ccp4 *.cube *.raw *.dcm *.tif *.tiff *.vti *.vtk *.xyz *.pwn *.ply *.csv *.txt *.pts);;Volumen (*.nrrd *.nhdr *.nii *.nii.gz *.mhd *.mha *.mrc *.map *.ccp4 *.cube *.raw *.dcm *.tif *.tiff *.vti *.vtk);;OpenVDB (*.vdb);;Punktmengen (*.xyz *.pwn *.ply *.csv *.txt *.pts);;Alle Dateien (*)</translation>
    </message>
    <message>
        <source>Chord tolerance in grid cells (0: one vertex per lattice edge):</source>
        <translation>Sehnentoleranz in Gitterzellen (0: ein Eckpunkt je Gitterkante):</translation>
    </message>
</context>
<context>
    <name>PointFitPanel</name>
    <message>
        <source>Point set fit</source>
        <translation>Anpassung der Punktwolke</translation>
    </message>
    <message>
        <source>Auto (best fit)</source>
        <translation>Automatisch (beste Anpassung)</translation>
    </message>
    <message>
        <source>Wendland RBF</source>
        <translation>Wendland-RBF</translation>
    </message>
    <message>
        <source>Thin-plate RBF</source>
        <translation>Thin-Plate-RBF</translation>
    </message>
    <message>
        <source>Robust MLS</source>
        <translation>Robuste MLS</translation>
    </message>
    <message>
        <source>Partition of unity</source>
        <translation>Zerlegung der Eins</translation>
    </message>
    <message>
        <source>Poisson (CGAL)</source>
        <translation>Poisson (CGAL)</translation>
    </message>
    <message>
        <source>How point sets are turned into a field; Auto fits robust MLS and partition of unity and keeps the one that matches the points better</source>
        <translation>Wie aus Punktwolken ein Feld wird; Automatisch passt robuste MLS und Zerlegung der Eins an und behält die, die besser zu den Punkten passt</translation>
    </message>
    <message>
        <source>Method:</source>
        <translation>Methode:</translation>
    </message>
    <message>
        <source>Oriented points: beyond this many point spacings from the data the field is outside, so no surface appears far from the points (0 = chosen from the data)</source>
        <translation>Orientierte Punkte: weiter als so viele Punktabstände von den Daten entfernt ist das Feld außen, so entsteht keine Fläche fern der Punkte (0 = aus den Daten bestimmt)</translation>
    </message>
    <message>
        <source>auto</source>
        <translation>automatisch</translation>
    </message>
    <message>
        <source>Band:</source>
        <translation>Band:</translation>
    </message>
    <message>
        <source>Fit tolerance as a fraction of the diagonal (0 = from the data&apos;s noise)</source>
        <translation>Anpassungstoleranz als Anteil der Diagonale (0 = aus dem Rauschen der Daten)</translation>
    </message>
    <message>
        <source>Tolerance:</source>
        <translation>Toleranz:</translation>
    </message>
    <message>
        <source>Neighbours per local fit (MLS, partition of unity, Wendland; 0 = per method)</source>
        <translation>Nachbarn je lokaler Anpassung (MLS, Zerlegung der Eins, Wendland; 0 = je nach Methode)</translation>
    </message>
    <message>
        <source>Neighbours:</source>
        <translation>Nachbarn:</translation>
    </message>
</context>
<context>
    <name>PolyIsoWidget</name>
    <message>
        <source>Cannot upload the grid to the GPU: %1</source>
        <translation>Das Raster kann nicht auf die GPU hochgeladen werden: %1</translation>
    </message>
    <message>
        <source>function</source>
        <translation>Funktion</translation>
    </message>
    <message>
        <source>volume %1x%2x%3</source>
        <translation>Volumen %1x%2x%3</translation>
    </message>
    <message>
        <source>Invalid image size %1x%2</source>
        <translation>Ungültige Bildgröße %1x%2</translation>
    </message>
    <message>
        <source>Cannot render an image: the OpenGL context is not available (show the widget first)</source>
        <translation>Bild kann nicht gerendert werden: Der OpenGL-Kontext ist nicht verfügbar (zeigen Sie das Widget zuerst an)</translation>
    </message>
    <message>
        <source>Cannot render an image: no field is loaded</source>
        <translation>Bild kann nicht gerendert werden: Es ist kein Feld geladen</translation>
    </message>
    <message>
        <source>Rendering failed: %1</source>
        <translation>Rendern fehlgeschlagen: %1</translation>
    </message>
    <message>
        <source>OpenGL 4.5 core is not available: %1</source>
        <translation>OpenGL 4.5 Core ist nicht verfügbar: %1</translation>
    </message>
    <message>
        <source>Cannot re-brick the sparse grid for the new isovalue or slice (the last grid stays): %1</source>
        <translation>Das dünnbesetzte Raster kann für den neuen Isowert oder Schnitt nicht neu in Blöcke aufgeteilt werden (das letzte Raster bleibt): %1</translation>
    </message>
    <message>
        <source>There is no surface to export: no field is loaded</source>
        <translation>Es gibt keine Oberfläche zum Exportieren: kein Feld geladen</translation>
    </message>
    <message>
        <source>An export is already running</source>
        <translation>Ein Export läuft bereits</translation>
    </message>
    <message>
        <source>The isovalue must be finite</source>
        <translation>Der Isowert muss endlich sein</translation>
    </message>
    <message>
        <source>The sparse grid on screen does not cover the isovalue %1</source>
        <translation>Das angezeigte dünn besetzte Gitter deckt den Isowert %1 nicht ab</translation>
    </message>
    <message>
        <source>The ray-casting shaders cannot be built by this OpenGL driver: %1</source>
        <translation>Die Raycasting-Shader lassen sich mit diesem OpenGL-Treiber nicht erstellen: %1</translation>
    </message>
    <message>
        <source>OpenGL could not be set up: %1</source>
        <translation>OpenGL konnte nicht eingerichtet werden: %1</translation>
    </message>
    <message>
        <source>OpenGL is not available: the window system (Qt platform &quot;%1&quot;) could not create an OpenGL context. PolyIso needs OpenGL 4.5 core: check the graphics driver, or use Mesa&apos;s software renderer (llvmpipe).</source>
        <translation>OpenGL ist nicht verfügbar: Das Fenstersystem (Qt-Plattform „%1“) konnte keinen OpenGL-Kontext anlegen. PolyIso braucht OpenGL 4.5 Core: Prüfen Sie den Grafiktreiber oder verwenden Sie Mesas Software-Renderer (llvmpipe).</translation>
    </message>
    <message>
        <source>OpenGL 4.5 core is not available: the driver gives OpenGL %1.%2 (%3). Update the graphics driver, or use Mesa&apos;s software renderer (llvmpipe).</source>
        <translation>OpenGL 4.5 Core ist nicht verfügbar: Der Treiber bietet OpenGL %1.%2 (%3). Aktualisieren Sie den Grafiktreiber oder verwenden Sie Mesas Software-Renderer (llvmpipe).</translation>
    </message>
    <message>
        <source>core profile</source>
        <translation>Core-Profil</translation>
    </message>
    <message>
        <source>compatibility profile</source>
        <translation>Kompatibilitätsprofil</translation>
    </message>
    <message>
        <source>no profile</source>
        <translation>kein Profil</translation>
    </message>
    <message>
        <source>polynomials built</source>
        <translation>aufgestellte Polynome</translation>
    </message>
    <message>
        <source>root iterations</source>
        <translation>Nullstellen-Iterationen</translation>
    </message>
    <message>
        <source>pyramid tests</source>
        <translation>Pyramidentests</translation>
    </message>
    <message>
        <source>cells visited</source>
        <translation>besuchte Zellen</translation>
    </message>
    <message>
        <source>%1: no counters in paper march mode (the debug view counts the work of the Exact ray caster; the frame is drawn as usual)</source>
        <translation>%1: im Paper-Marching-Modus gibt es keine Zähler (die Debug-Ansicht zählt die Arbeit des exakten Raycasters; das Bild wird wie gewohnt gezeichnet)</translation>
    </message>
    <message>
        <source>%1: mean %2, max %3 per pixel</source>
        <translation>%1: Mittel %2, Maximum %3 je Pixel</translation>
    </message>
    <message>
        <source>The chord tolerance must be 0 or a positive number of grid cells</source>
        <translation>Die Sehnentoleranz muss 0 oder eine positive Anzahl Gitterzellen sein</translation>
    </message>
</context>
<context>
    <name>QObject</name>
    <message>
        <source>%1 GiB</source>
        <translation>%1 GiB</translation>
    </message>
    <message>
        <source>%1 MiB</source>
        <translation>%1 MiB</translation>
    </message>
    <message>
        <source>%1 KiB</source>
        <translation>%1 KiB</translation>
    </message>
    <message>
        <source>Build cancelled</source>
        <translation>Erstellung abgebrochen</translation>
    </message>
    <message>
        <source>Not enough memory to build the grid</source>
        <translation>Nicht genügend Speicher, um das Raster zu erstellen</translation>
    </message>
    <message>
        <source>A dense grid of %1x%2x%3 cells needs %4 MiB of GPU memory, more than the budget of %5 MiB; use sparse bricks or fewer cells</source>
        <translation>Ein volles Raster aus %1x%2x%3 Zellen braucht %4 MiB GPU-Speicher, mehr als das Budget von %5 MiB; verwenden Sie dünnbesetzte Blöcke oder weniger Zellen</translation>
    </message>
    <message>
        <source>Not enough memory to export the mesh</source>
        <translation>Nicht genug Speicher, um das Netz zu exportieren</translation>
    </message>
</context>
<context>
    <name>RawDialog</name>
    <message>
        <source>Open raw volume</source>
        <translation>Rohvolumen öffnen</translation>
    </message>
    <message>
        <source>File: %1 (%2 bytes)</source>
        <translation>Datei: %1 (%2 Byte)</translation>
    </message>
    <message>
        <source>Voxels along %1 (x fastest in the file)</source>
        <translation>Voxel entlang %1 (x läuft in der Datei am schnellsten)</translation>
    </message>
    <message>
        <source>Voxel spacing along %1 in world units</source>
        <translation>Voxelabstand entlang %1 in Welteinheiten</translation>
    </message>
    <message>
        <source>Dimensions:</source>
        <translation>Abmessungen:</translation>
    </message>
    <message>
        <source>Value type:</source>
        <translation>Datentyp:</translation>
    </message>
    <message>
        <source>Byte order:</source>
        <translation>Byte-Reihenfolge:</translation>
    </message>
    <message>
        <source>Spacing:</source>
        <translation>Abstand:</translation>
    </message>
    <message>
        <source>Bytes to skip before the voxel data (a header)</source>
        <translation>Vor den Voxeldaten zu überspringende Bytes (Header)</translation>
    </message>
    <message>
        <source>Header bytes:</source>
        <translation>Header-Bytes:</translation>
    </message>
    <message>
        <source>Layout needs %1 of the file&apos;s %2 bytes.</source>
        <translation>Das Layout benötigt %1 der %2 Byte der Datei.</translation>
    </message>
    <message>
        <source>Layout needs %1 bytes but the file has only %2.</source>
        <translation>Das Layout benötigt %1 Byte, die Datei hat aber nur %2.</translation>
    </message>
    <message>
        <source>Little-endian</source>
        <translation>Little-Endian</translation>
    </message>
    <message>
        <source>Big-endian</source>
        <translation>Big-Endian</translation>
    </message>
</context>
<context>
    <name>RenderPanel</name>
    <message>
        <source>Rendering</source>
        <translation>Darstellung</translation>
    </message>
    <message>
        <source>Exact (cell roots)</source>
        <translation>Exakt (Nullstellen je Zelle)</translation>
    </message>
    <message>
        <source>Paper march (baseline)</source>
        <translation>Paper-Marching (Referenz)</translation>
    </message>
    <message>
        <source>Exact: every crossing of the spline. Paper march: the paper&apos;s fixed steps, for comparison</source>
        <translation>Exakt: jeder Schnittpunkt mit dem Spline. Paper-Marching: die festen Schritte aus dem Paper, zum Vergleich</translation>
    </message>
    <message>
        <source>Mode:</source>
        <translation>Modus:</translation>
    </message>
    <message>
        <source>Paper march: steps per ray (Mmax)</source>
        <translation>Paper-Marching: Schritte pro Strahl (Mmax)</translation>
    </message>
    <message>
        <source>Mmax:</source>
        <translation>Mmax:</translation>
    </message>
    <message>
        <source>native</source>
        <translation>nativ</translation>
    </message>
    <message>
        <source>Cells along the longest axis (0 = the volume&apos;s own resolution)</source>
        <translation>Zellen entlang der längsten Achse (0 = Originalauflösung des Volumens)</translation>
    </message>
    <message>
        <source>Build</source>
        <translation>Erstellen</translation>
    </message>
    <message>
        <source>Rebuild the grid at this resolution in the background</source>
        <translation>Raster im Hintergrund mit dieser Auflösung neu erstellen</translation>
    </message>
    <message>
        <source>Grid N:</source>
        <translation>Raster N:</translation>
    </message>
    <message>
        <source>GPU memory the grid will take (dense coefficients and bounds)</source>
        <translation>GPU-Speicherbedarf des Rasters (dichte Koeffizienten und Schranken)</translation>
    </message>
    <message>
        <source>Iso range:</source>
        <translation>Isobereich:</translation>
    </message>
    <message>
        <source>Sparse bricks: keep the bricks for every isovalue in this range, so the isovalue moves inside it without re-bricking</source>
        <translation>Dünnbesetzte Blöcke: die Blöcke für jeden Isowert in diesem Bereich behalten, damit sich der Isowert darin ohne Neuaufteilung bewegen lässt</translation>
    </message>
    <message>
        <source>Lowest isovalue the sparse grid keeps bricks for</source>
        <translation>Kleinster Isowert, für den das dünnbesetzte Raster Blöcke behält</translation>
    </message>
    <message>
        <source>Highest isovalue the sparse grid keeps bricks for</source>
        <translation>Größter Isowert, für den das dünnbesetzte Raster Blöcke behält</translation>
    </message>
    <message>
        <source> MiB</source>
        <translation> MiB</translation>
    </message>
    <message>
        <source>no limit</source>
        <translation>keine Grenze</translation>
    </message>
    <message>
        <source>GPU memory a grid may take; a build or re-brick over it fails and the current scene stays</source>
        <translation>GPU-Speicher, den ein Raster belegen darf; ein Aufbau oder eine Neuaufteilung darüber schlägt fehl, und die aktuelle Szene bleibt erhalten</translation>
    </message>
    <message>
        <source>GPU budget:</source>
        <translation>GPU-Budget:</translation>
    </message>
    <message>
        <source>Light direction: azimuth in view space (degrees)</source>
        <translation>Lichtrichtung: Azimut im Sichtraum (Grad)</translation>
    </message>
    <message>
        <source>Light direction: elevation in view space (degrees)</source>
        <translation>Lichtrichtung: Höhenwinkel im Sichtraum (Grad)</translation>
    </message>
    <message>
        <source>Light:</source>
        <translation>Licht:</translation>
    </message>
    <message>
        <source>Background colour</source>
        <translation>Hintergrundfarbe</translation>
    </message>
    <message>
        <source>Background:</source>
        <translation>Hintergrund:</translation>
    </message>
    <message>
        <source>native resolution</source>
        <translation>native Auflösung</translation>
    </message>
    <message>
        <source>native: %1 on the GPU</source>
        <translation>nativ: %1 auf der GPU</translation>
    </message>
    <message>
        <source>%1 on the GPU (paper&apos;s layout: %2)</source>
        <translation>%1 auf der GPU (Layout aus dem Paper: %2)</translation>
    </message>
    <message>
        <source>Off (shaded frame)</source>
        <translation>Aus (schattiertes Bild)</translation>
    </message>
    <message>
        <source>Cells visited</source>
        <translation>Besuchte Zellen</translation>
    </message>
    <message>
        <source>Polynomials built</source>
        <translation>Aufgestellte Polynome</translation>
    </message>
    <message>
        <source>Root iterations</source>
        <translation>Nullstellen-Iterationen</translation>
    </message>
    <message>
        <source>Pyramid tests</source>
        <translation>Pyramidentests</translation>
    </message>
    <message>
        <source>Shows a heat map of the Exact ray caster&apos;s work per pixel instead of the shaded frame (black = none, yellow = the frame&apos;s largest count)</source>
        <translation>Zeigt statt des schattierten Bildes eine Heatmap der Arbeit des exakten Raycasters je Pixel (schwarz = keine, gelb = der größte Wert des Bildes)</translation>
    </message>
    <message>
        <source>Debug view:</source>
        <translation>Debug-Ansicht:</translation>
    </message>
    <message>
        <source>Work of the last debug-view frame</source>
        <translation>Arbeit des letzten Bildes der Debug-Ansicht</translation>
    </message>
</context>
<context>
    <name>Scene</name>
    <message>
        <source>bad value for property &apos;%1&apos;</source>
        <translation>ungültiger Wert für die Eigenschaft „%1“</translation>
    </message>
</context>
<context>
    <name>SlicePanel</name>
    <message>
        <source>Slice</source>
        <translation>Schnitt</translation>
    </message>
    <message>
        <source>Show slice</source>
        <translation>Schnitt anzeigen</translation>
    </message>
    <message>
        <source>An axis-aligned slice colour-mapped from the field (S)</source>
        <translation>Achsenparalleler Schnitt, über die Farbtabelle aus dem Feld eingefärbt (S)</translation>
    </message>
    <message>
        <source>X</source>
        <translation>X</translation>
    </message>
    <message>
        <source>Y</source>
        <translation>Y</translation>
    </message>
    <message>
        <source>Z</source>
        <translation>Z</translation>
    </message>
    <message>
        <source>Axis:</source>
        <translation>Achse:</translation>
    </message>
    <message>
        <source>Slice position across the domain</source>
        <translation>Lage des Schnitts im Gebiet</translation>
    </message>
    <message>
        <source>Position:</source>
        <translation>Position:</translation>
    </message>
    <message>
        <source>Slice opacity</source>
        <translation>Deckkraft des Schnitts</translation>
    </message>
    <message>
        <source>Opacity:</source>
        <translation>Deckkraft:</translation>
    </message>
    <message>
        <source>Grayscale</source>
        <translation>Graustufen</translation>
    </message>
    <message>
        <source>Viridis</source>
        <translation>Viridis</translation>
    </message>
    <message>
        <source>Cool to warm</source>
        <translation>Kalt bis warm</translation>
    </message>
    <message>
        <source>Colour map:</source>
        <translation>Farbtabelle:</translation>
    </message>
    <message>
        <source>Field value at the low end of the colour map</source>
        <translation>Feldwert am unteren Ende der Farbtabelle</translation>
    </message>
    <message>
        <source>Field value at the high end of the colour map</source>
        <translation>Feldwert am oberen Ende der Farbtabelle</translation>
    </message>
    <message>
        <source>Window:</source>
        <translation>Fenster:</translation>
    </message>
    <message>
        <source>Clip box</source>
        <translation>Clipping-Box</translation>
    </message>
    <message>
        <source>Clip to box</source>
        <translation>Auf Box zuschneiden</translation>
    </message>
    <message>
        <source>Clip box minimum along %1 (fraction of the domain)</source>
        <translation>Minimum der Clipping-Box entlang %1 (Anteil am Gebiet)</translation>
    </message>
    <message>
        <source>Clip box maximum along %1 (fraction of the domain)</source>
        <translation>Maximum der Clipping-Box entlang %1 (Anteil am Gebiet)</translation>
    </message>
    <message>
        <source>Min:</source>
        <translation>Min:</translation>
    </message>
    <message>
        <source>Max:</source>
        <translation>Max:</translation>
    </message>
</context>
<context>
    <name>StatusPanel</name>
    <message>
        <source>Cancel</source>
        <translation>Abbrechen</translation>
    </message>
    <message>
        <source>Cancel the grid build (Esc); the current scene stays</source>
        <translation>Rastererstellung abbrechen (Esc); die aktuelle Szene bleibt erhalten</translation>
    </message>
    <message>
        <source>Sparse grid: bricks stored on the GPU / all bricks of the grid</source>
        <translation>Dünnbesetztes Raster: auf der GPU gespeicherte Blöcke / alle Blöcke des Rasters</translation>
    </message>
    <message>
        <source>Point set: the method that fitted it and the share of points it matches within its tolerance</source>
        <translation>Punktwolke: die Methode, die sie angepasst hat, und der Anteil der Punkte, die sie innerhalb ihrer Toleranz trifft</translation>
    </message>
    <message>
        <source>grid %1x%2x%3</source>
        <translation>Raster %1x%2x%3</translation>
    </message>
    <message>
        <source>GPU %1</source>
        <translation>GPU %1</translation>
    </message>
    <message>
        <source>bricks %1/%2, re-bricking...</source>
        <translation>Blöcke %1/%2, Neuaufteilung läuft...</translation>
    </message>
    <message>
        <source>bricks %1/%2</source>
        <translation>Blöcke %1/%2</translation>
    </message>
    <message>
        <source>label map: smoothed</source>
        <translation>Label-Karte: geglättet</translation>
    </message>
    <message>
        <source>labels: smoothed</source>
        <translation>Labels: geglättet</translation>
    </message>
    <message>
        <source>smoothed (%1 voxels)</source>
        <translation>geglättet (%1 Voxel)</translation>
    </message>
    <message>
        <source>B-spline approximation</source>
        <translation>B-Spline-Approximation</translation>
    </message>
    <message>
        <source>%1 ms</source>
        <translation>%1 ms</translation>
    </message>
    <message>
        <source>fit: %1 (auto), %2% of points within tolerance</source>
        <translation>Anpassung: %1 (automatisch), %2 % der Punkte innerhalb der Toleranz</translation>
    </message>
    <message>
        <source>fit: %1, %2% of points within tolerance</source>
        <translation>Anpassung: %1, %2 % der Punkte innerhalb der Toleranz</translation>
    </message>
    <message>
        <source>fit: %1 (auto)</source>
        <translation>Anpassung: %1 (automatisch)</translation>
    </message>
    <message>
        <source>fit: %1</source>
        <translation>Anpassung: %1</translation>
    </message>
    <message>
        <source>value %1 at (%2, %3, %4)</source>
        <translation>Wert %1 bei (%2, %3, %4)</translation>
    </message>
    <message>
        <source>robust MLS</source>
        <translation>robuste MLS</translation>
    </message>
    <message>
        <source>partition of unity</source>
        <translation>Zerlegung der Eins</translation>
    </message>
    <message>
        <source>Wendland RBF</source>
        <translation>Wendland-RBF</translation>
    </message>
    <message>
        <source>thin-plate RBF</source>
        <translation>Thin-Plate-RBF</translation>
    </message>
    <message>
        <source>Poisson</source>
        <translation>Poisson</translation>
    </message>
</context>
<context>
    <name>SurfacePanel</name>
    <message>
        <source>Isosurface</source>
        <translation>Isofläche</translation>
    </message>
    <message>
        <source>Value:</source>
        <translation>Wert:</translation>
    </message>
    <message>
        <source>Colour of the main isosurface</source>
        <translation>Farbe der Haupt-Isofläche</translation>
    </message>
    <message>
        <source>Surface colour</source>
        <translation>Flächenfarbe</translation>
    </message>
    <message>
        <source>Colour:</source>
        <translation>Farbe:</translation>
    </message>
    <message>
        <source>Opacity of the main isosurface (1 = opaque)</source>
        <translation>Deckkraft der Haupt-Isofläche (1 = undurchsichtig)</translation>
    </message>
    <message>
        <source>Opacity:</source>
        <translation>Deckkraft:</translation>
    </message>
    <message>
        <source>More isosurfaces</source>
        <translation>Weitere Isoflächen</translation>
    </message>
    <message>
        <source>Value</source>
        <translation>Wert</translation>
    </message>
    <message>
        <source>Colour</source>
        <translation>Farbe</translation>
    </message>
    <message>
        <source>Opacity</source>
        <translation>Deckkraft</translation>
    </message>
    <message>
        <source>Transparent isosurfaces, composited front to back with the main one</source>
        <translation>Transparente Isoflächen, die von vorne nach hinten mit der Haupt-Isofläche überlagert werden</translation>
    </message>
    <message>
        <source>Add</source>
        <translation>Hinzufügen</translation>
    </message>
    <message>
        <source>Add a transparent isosurface at the current isovalue</source>
        <translation>Transparente Isofläche beim aktuellen Isowert hinzufügen</translation>
    </message>
    <message>
        <source>Remove</source>
        <translation>Entfernen</translation>
    </message>
    <message>
        <source>Remove the selected isosurface</source>
        <translation>Ausgewählte Isofläche entfernen</translation>
    </message>
    <message>
        <source>At most %1 extra isosurfaces.</source>
        <translation>Höchstens %1 zusätzliche Isoflächen.</translation>
    </message>
    <message>
        <source>Isovalue of this surface</source>
        <translation>Isowert dieser Fläche</translation>
    </message>
    <message>
        <source>Colour of this surface</source>
        <translation>Farbe dieser Fläche</translation>
    </message>
    <message>
        <source>Opacity of this surface</source>
        <translation>Deckkraft dieser Fläche</translation>
    </message>
</context>
<context>
    <name>main</name>
    <message>
        <source>Explore isosurfaces of smooth fields and volumes.</source>
        <translation>Isoflächen glatter Felder und Volumen erkunden.</translation>
    </message>
    <message>
        <source>file, analytic:NAME or expr:... (default: the built-in scene)</source>
        <translation>Datei, analytic:NAME oder expr:... (Standard: die eingebaute Szene)</translation>
    </message>
    <message>
        <source>open a scene file</source>
        <translation>Szenendatei öffnen</translation>
    </message>
    <message>
        <source>cells along the longest axis</source>
        <translation>Zellen entlang der längsten Achse</translation>
    </message>
    <message>
        <source>save a screenshot once the scene is built, then quit</source>
        <translation>Bildschirmfoto speichern, sobald die Szene erstellt ist, dann beenden</translation>
    </message>
    <message>
        <source>screenshot size (default 1280x800)</source>
        <translation>Größe des Bildschirmfotos (Standard: 1280x800)</translation>
    </message>
    <message>
        <source>save a picture of the whole window once the scene is built, then quit</source>
        <translation>ein Bild des ganzen Fensters speichern, sobald die Szene erstellt ist, dann beenden</translation>
    </message>
    <message>
        <source>cannot write &apos;%1&apos;</source>
        <translation>&apos;%1&apos; kann nicht geschrieben werden</translation>
    </message>
    <message>
        <source>keep only the grid bricks the scene needs on the GPU (Exact mode)</source>
        <translation>nur die Rasterblöcke auf der GPU halten, die die Szene braucht (Modus Exakt)</translation>
    </message>
    <message>
        <source>use the dense grid (the default unless sparse bricks were chosen last time)</source>
        <translation>das volle Raster verwenden (Voreinstellung, sofern nicht zuletzt dünnbesetzte Blöcke gewählt wurden)</translation>
    </message>
    <message>
        <source>isovalue range the sparse grid keeps bricks for</source>
        <translation>Isowertbereich, für den das dünnbesetzte Raster Blöcke behält</translation>
    </message>
    <message>
        <source>--sparse and --dense exclude each other</source>
        <translation>--sparse und --dense schließen einander aus</translation>
    </message>
    <message>
        <source>bad --iso-range &apos;%1&apos; (expected LO:HI with LO &lt;= HI)</source>
        <translation>ungültiges --iso-range &apos;%1&apos; (erwartet LO:HI mit LO &lt;= HI)</translation>
    </message>
    <message>
        <source>PolyIso</source>
        <translation>PolyIso</translation>
    </message>
</context>
</TS>
