<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="ja_JP">
<context>
    <name>HistogramSlider</name>
    <message>
        <source>Isovalue: drag to move the isosurface (re-renders live, no rebuild)</source>
        <translation>等値: ドラッグして等値面を移動 (再構築なしでその場で再描画)</translation>
    </message>
    <message>
        <source>Isovalue</source>
        <translation>等値</translation>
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
        <translation>コントロール</translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation>キャンセル</translation>
    </message>
    <message>
        <source>Scene</source>
        <translation>シーン</translation>
    </message>
    <message>
        <source>Build cancelled; the previous scene stays.</source>
        <translation>構築をキャンセルしました。前のシーンはそのまま残ります。</translation>
    </message>
    <message>
        <source>Cannot open data</source>
        <translation>データを開けません</translation>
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
        <translation>ファイル(&amp;F)</translation>
    </message>
    <message>
        <source>&amp;Open...</source>
        <translation>開く(&amp;O)...</translation>
    </message>
    <message>
        <source>Open &amp;raw volume...</source>
        <translation>RAW ボリュームを開く(&amp;R)...</translation>
    </message>
    <message>
        <source>Open &amp;recent</source>
        <translation>最近使ったファイル(&amp;T)</translation>
    </message>
    <message>
        <source>Open &amp;scene...</source>
        <translation>シーンを開く(&amp;S)...</translation>
    </message>
    <message>
        <source>Ctrl+Shift+O</source>
        <translation>Ctrl+Shift+O</translation>
    </message>
    <message>
        <source>Sa&amp;ve scene...</source>
        <translation>シーンを保存(&amp;V)...</translation>
    </message>
    <message>
        <source>Save screens&amp;hot...</source>
        <translation>スクリーンショットを保存(&amp;H)...</translation>
    </message>
    <message>
        <source>Ctrl+Shift+S</source>
        <translation>Ctrl+Shift+S</translation>
    </message>
    <message>
        <source>&amp;Quit</source>
        <translation>終了(&amp;Q)</translation>
    </message>
    <message>
        <source>F&amp;ield</source>
        <translation>フィールド(&amp;I)</translation>
    </message>
    <message>
        <source>Hydrogen 3d orbital</source>
        <translation>水素の 3d 軌道</translation>
    </message>
    <message>
        <source>Marschner-Lobb</source>
        <translation>Marschner-Lobb</translation>
    </message>
    <message>
        <source>Tangle cube</source>
        <translation>タングルキューブ</translation>
    </message>
    <message>
        <source>Torus</source>
        <translation>トーラス</translation>
    </message>
    <message>
        <source>Sphere</source>
        <translation>球</translation>
    </message>
    <message>
        <source>Thin shell</source>
        <translation>薄い球殻</translation>
    </message>
    <message>
        <source>&amp;Expression...</source>
        <translation>式(&amp;E)...</translation>
    </message>
    <message>
        <source>Ctrl+E</source>
        <translation>Ctrl+E</translation>
    </message>
    <message>
        <source>&amp;Default scene</source>
        <translation>デフォルトシーン(&amp;D)</translation>
    </message>
    <message>
        <source>&amp;View</source>
        <translation>表示(&amp;V)</translation>
    </message>
    <message>
        <source>&amp;Reset view</source>
        <translation>表示をリセット(&amp;R)</translation>
    </message>
    <message>
        <source>R</source>
        <translation>R</translation>
    </message>
    <message>
        <source>View along &amp;X</source>
        <translation>X 軸方向から表示(&amp;X)</translation>
    </message>
    <message>
        <source>View along &amp;Y</source>
        <translation>Y 軸方向から表示(&amp;Y)</translation>
    </message>
    <message>
        <source>View along &amp;Z</source>
        <translation>Z 軸方向から表示(&amp;Z)</translation>
    </message>
    <message>
        <source>&amp;Orthographic projection</source>
        <translation>平行投影(&amp;O)</translation>
    </message>
    <message>
        <source>O</source>
        <translation>O</translation>
    </message>
    <message>
        <source>Show &amp;slice</source>
        <translation>スライスを表示(&amp;S)</translation>
    </message>
    <message>
        <source>S</source>
        <translation>S</translation>
    </message>
    <message>
        <source>&amp;Cancel build</source>
        <translation>構築をキャンセル(&amp;C)</translation>
    </message>
    <message>
        <source>&amp;Settings</source>
        <translation>設定(&amp;S)</translation>
    </message>
    <message>
        <source>&amp;Language</source>
        <translation>言語(&amp;L)</translation>
    </message>
    <message>
        <source>System default</source>
        <translation>システムの既定</translation>
    </message>
    <message>
        <source>&amp;Help</source>
        <translation>ヘルプ(&amp;H)</translation>
    </message>
    <message>
        <source>&amp;Keyboard shortcuts</source>
        <translation>キーボードショートカット(&amp;K)</translation>
    </message>
    <message>
        <source>Keyboard shortcuts</source>
        <translation>キーボードショートカット</translation>
    </message>
    <message>
        <source>&amp;About PolyIso</source>
        <translation>PolyIso について(&amp;A)</translation>
    </message>
    <message>
        <source>About PolyIso</source>
        <translation>PolyIso について</translation>
    </message>
    <message>
        <source>&lt;b&gt;PolyIso&lt;/b&gt; renders isosurfaces of smooth fields by ray casting a quadratic B-spline coefficient grid on the GPU, without building a mesh.</source>
        <translation>&lt;b&gt;PolyIso&lt;/b&gt; は、2 次 B スプラインの係数グリッドを GPU 上でレイキャスティングすることで、メッシュを生成せずに滑らかなフィールドの等値面をレンダリングします。</translation>
    </message>
    <message>
        <source>PolyIso — %1</source>
        <translation>PolyIso — %1</translation>
    </message>
    <message>
        <source>Default scene</source>
        <translation>デフォルトシーン</translation>
    </message>
    <message>
        <source>not a PolyIso scene (missing &quot;format&quot;: &quot;polyiso-scene&quot;)</source>
        <translation>PolyIso のシーンではありません (&quot;format&quot;: &quot;polyiso-scene&quot; がありません)</translation>
    </message>
    <message>
        <source>the scene names no data source</source>
        <translation>シーンにデータソースが指定されていません</translation>
    </message>
    <message>
        <source>Cannot read scene &apos;%1&apos;: %2</source>
        <translation>シーン「%1」を読み込めません: %2</translation>
    </message>
    <message>
        <source>Scene &apos;%1&apos; is not valid JSON: %2</source>
        <translation>シーン「%1」は有効な JSON ではありません: %2</translation>
    </message>
    <message>
        <source>Scene &apos;%1&apos;: %2</source>
        <translation>シーン「%1」: %2</translation>
    </message>
    <message>
        <source>Cannot write scene &apos;%1&apos;: %2</source>
        <translation>シーン「%1」を書き込めません: %2</translation>
    </message>
    <message>
        <source>Cannot write &apos;%1&apos;</source>
        <translation>「%1」に書き込めません</translation>
    </message>
    <message>
        <source>Open data</source>
        <translation>データを開く</translation>
    </message>
    <message>
        <source>Open raw volume</source>
        <translation>RAW ボリュームを開く</translation>
    </message>
    <message>
        <source>Expression field</source>
        <translation>式によるフィールド</translation>
    </message>
    <message>
        <source>f(x, y, z) =   (optionally @xmin,ymin,zmin,xmax,ymax,zmax)</source>
        <translation>f(x, y, z) =   (省略可: @xmin,ymin,zmin,xmax,ymax,zmax)</translation>
    </message>
    <message>
        <source>Open scene</source>
        <translation>シーンを開く</translation>
    </message>
    <message>
        <source>PolyIso scenes (*.json)</source>
        <translation>PolyIso シーン (*.json)</translation>
    </message>
    <message>
        <source>Save scene</source>
        <translation>シーンを保存</translation>
    </message>
    <message>
        <source>Screenshot</source>
        <translation>スクリーンショット</translation>
    </message>
    <message>
        <source>Image size (width x height):</source>
        <translation>画像サイズ (幅 x 高さ):</translation>
    </message>
    <message>
        <source>&apos;%1&apos; is not a size like 1920x1080</source>
        <translation>「%1」は 1920x1080 のような形式のサイズではありません</translation>
    </message>
    <message>
        <source>Save screenshot</source>
        <translation>スクリーンショットを保存</translation>
    </message>
    <message>
        <source>PNG images (*.png)</source>
        <translation>PNG 画像 (*.png)</translation>
    </message>
    <message>
        <source>The language changes when PolyIso starts next time.</source>
        <translation>言語は PolyIso の次回起動時に切り替わります。</translation>
    </message>
    <message>
        <source>Left drag: orbit    Right/middle drag or Shift+drag: pan    Wheel: zoom
R: reset view    X/Y/Z: view along an axis (Shift: from the other side)
O: orthographic/perspective    S: slice    +/-: zoom    arrows: orbit
Esc: cancel the build    %1: open    %2: open scene    %3: save scene
%4: screenshot    %5: expression field</source>
        <translation>左ドラッグ: 回転    右/中ドラッグまたは Shift+ドラッグ: パン    ホイール: ズーム
R: 表示をリセット    X/Y/Z: 軸方向から表示 (Shift: 反対側から)
O: 平行投影/透視投影    S: スライス    +/-: ズーム    矢印キー: 回転
Esc: 構築をキャンセル    %1: 開く    %2: シーンを開く    %3: シーンを保存
%4: スクリーンショット    %5: 式によるフィールド</translation>
    </message>
    <message>
        <source>Sparse &amp;bricks</source>
        <translation>疎ブリック(&amp;B)</translation>
    </message>
    <message>
        <source>Keep only the bricks the isovalues, the iso range and the slice need on the GPU (Exact mode; the paper&apos;s march draws the dense grid)</source>
        <translation>等値、等値の範囲、スライスに必要なブリックだけを GPU に保持します (厳密モード。論文のマーチングは密なグリッドで描画します)</translation>
    </message>
    <message>
        <source>&amp;Reconstruction</source>
        <translation>再構成(&amp;R)</translation>
    </message>
    <message>
        <source>&amp;Auto (smooth masks and label maps)</source>
        <translation>自動 (マスクとラベルマップを平滑化)(&amp;A)</translation>
    </message>
    <message>
        <source>&amp;Interpolate (exact at the samples)</source>
        <translation>補間 (サンプル点で厳密)(&amp;I)</translation>
    </message>
    <message>
        <source>A&amp;pproximate (B-spline approximation)</source>
        <translation>近似 (B スプライン近似)(&amp;P)</translation>
    </message>
    <message>
        <source>&amp;Smooth (Gaussian, shapes kept)</source>
        <translation>平滑化 (ガウス、形状を保持)(&amp;S)</translation>
    </message>
    <message>
        <source>&amp;Labels (smooth, voxels kept on their side)</source>
        <translation>ラベル (滑らか、ボクセルは元の側に保持)(&amp;L)</translation>
    </message>
    <message>
        <source>S&amp;moothing...</source>
        <translation>平滑化の強さ(&amp;M)...</translation>
    </message>
    <message>
        <source>Smoothing</source>
        <translation>平滑化</translation>
    </message>
    <message>
        <source>Smoothing of the Smooth reconstruction (voxels):</source>
        <translation>「平滑化」再構成の平滑化量 (ボクセル):</translation>
    </message>
    <message>
        <source>Open &amp;folder (DICOM series, TIFF stack)...</source>
        <translation>フォルダーを開く (DICOM シリーズ、TIFF スタック)(&amp;F)...</translation>
    </message>
    <message>
        <source>Open folder</source>
        <translation>フォルダーを開く</translation>
    </message>
    <message>
        <source>&amp;Export surface...</source>
        <translation>表面をエクスポート(&amp;E)...</translation>
    </message>
    <message>
        <source>Export surface</source>
        <translation>表面をエクスポート</translation>
    </message>
    <message>
        <source>Meshes (*.ply *.obj *.stl);;PLY with normals (*.ply);;OBJ (*.obj);;STL (*.stl)</source>
        <translation>メッシュ (*.ply *.obj *.stl);;法線付き PLY (*.ply);;OBJ (*.obj);;STL (*.stl)</translation>
    </message>
    <message>
        <source>Exporting the surface at %1...</source>
        <translation>等値 %1 の表面をエクスポートしています...</translation>
    </message>
    <message>
        <source>Exported %1: %2 vertices, %3 triangles.</source>
        <translation>%1 をエクスポートしました: 頂点 %2、三角形 %3。</translation>
    </message>
    <message>
        <source>Export cancelled; no file was written.</source>
        <translation>エクスポートを取り消しました。ファイルは書き込まれていません。</translation>
    </message>
    <message>
        <source>All supported (*.nrrd *.nhdr *.nii *.nii.gz *.mhd *.mha *.vdb *.mrc *.map *.ccp4 *.cube *.raw *.dcm *.tif *.tiff *.vti *.vtk *.xyz *.pwn *.ply *.csv *.txt *.pts);;Volumes (*.nrrd *.nhdr *.nii *.nii.gz *.mhd *.mha *.mrc *.map *.ccp4 *.cube *.raw *.dcm *.tif *.tiff *.vti *.vtk);;OpenVDB (*.vdb);;Point sets (*.xyz *.pwn *.ply *.csv *.txt *.pts);;All files (*)</source>
        <translation>サポートされているすべてのファイル (*.nrrd *.nhdr *.nii *.nii.gz *.mhd *.mha *.vdb *.mrc *.map *.ccp4 *.cube *.raw *.dcm *.tif *.tiff *.vti *.vtk *.xyz *.pwn *.ply *.csv *.txt *.pts);;ボリューム (*.nrrd *.nhdr *.nii *.nii.gz *.mhd *.mha *.mrc *.map *.ccp4 *.cube *.raw *.dcm *.tif *.tiff *.vti *.vtk);;OpenVDB (*.vdb);;点群 (*.xyz *.pwn *.ply *.csv *.txt *.pts);;すべてのファイル (*)</translation>
    </message>
    <message>
        <source>Chord tolerance in grid cells (0: one vertex per lattice edge):</source>
        <translation>弦の許容誤差（格子セル単位。0: 格子の辺ごとに頂点1つ）:</translation>
    </message>
</context>
<context>
    <name>PointFitPanel</name>
    <message>
        <source>Point set fit</source>
        <translation>点群のフィット</translation>
    </message>
    <message>
        <source>Auto (best fit)</source>
        <translation>自動（最良のフィット）</translation>
    </message>
    <message>
        <source>Wendland RBF</source>
        <translation>Wendland RBF</translation>
    </message>
    <message>
        <source>Thin-plate RBF</source>
        <translation>薄板スプライン RBF</translation>
    </message>
    <message>
        <source>Robust MLS</source>
        <translation>ロバスト MLS</translation>
    </message>
    <message>
        <source>Partition of unity</source>
        <translation>1 の分割</translation>
    </message>
    <message>
        <source>Poisson (CGAL)</source>
        <translation>Poisson（CGAL）</translation>
    </message>
    <message>
        <source>How point sets are turned into a field; Auto fits robust MLS and partition of unity and keeps the one that matches the points better</source>
        <translation>点群から場を作る方法。自動ではロバスト MLS と 1 の分割の両方をフィットし、点によく合う方を使います</translation>
    </message>
    <message>
        <source>Method:</source>
        <translation>手法:</translation>
    </message>
    <message>
        <source>Oriented points: beyond this many point spacings from the data the field is outside, so no surface appears far from the points (0 = chosen from the data)</source>
        <translation>向き付き点群: データからこの点間隔の数より離れた所では場を外側とし、点から遠くに面が現れないようにします（0 = データから決定）</translation>
    </message>
    <message>
        <source>auto</source>
        <translation>自動</translation>
    </message>
    <message>
        <source>Band:</source>
        <translation>帯域:</translation>
    </message>
    <message>
        <source>Fit tolerance as a fraction of the diagonal (0 = from the data&apos;s noise)</source>
        <translation>対角線に対するフィットの許容誤差（0 = データのノイズから決定）</translation>
    </message>
    <message>
        <source>Tolerance:</source>
        <translation>許容誤差:</translation>
    </message>
    <message>
        <source>Neighbours per local fit (MLS, partition of unity, Wendland; 0 = per method)</source>
        <translation>局所フィットごとの近傍点数（MLS、1 の分割、Wendland。0 = 手法ごとの既定値）</translation>
    </message>
    <message>
        <source>Neighbours:</source>
        <translation>近傍点数:</translation>
    </message>
</context>
<context>
    <name>PolyIsoWidget</name>
    <message>
        <source>Cannot upload the grid to the GPU: %1</source>
        <translation>グリッドを GPU に転送できません: %1</translation>
    </message>
    <message>
        <source>function</source>
        <translation>関数</translation>
    </message>
    <message>
        <source>volume %1x%2x%3</source>
        <translation>ボリューム %1x%2x%3</translation>
    </message>
    <message>
        <source>Invalid image size %1x%2</source>
        <translation>無効な画像サイズ %1x%2</translation>
    </message>
    <message>
        <source>Cannot render an image: the OpenGL context is not available (show the widget first)</source>
        <translation>画像をレンダリングできません: OpenGL コンテキストが利用できません (先にウィジェットを表示してください)</translation>
    </message>
    <message>
        <source>Cannot render an image: no field is loaded</source>
        <translation>画像をレンダリングできません: フィールドが読み込まれていません</translation>
    </message>
    <message>
        <source>Rendering failed: %1</source>
        <translation>レンダリングに失敗しました: %1</translation>
    </message>
    <message>
        <source>OpenGL 4.5 core is not available: %1</source>
        <translation>OpenGL 4.5 Core が利用できません: %1</translation>
    </message>
    <message>
        <source>Cannot re-brick the sparse grid for the new isovalue or slice (the last grid stays): %1</source>
        <translation>新しい等値またはスライスに合わせて疎グリッドを再ブリック化できません (直前のグリッドが残ります): %1</translation>
    </message>
    <message>
        <source>There is no surface to export: no field is loaded</source>
        <translation>エクスポートする表面がありません: フィールドが読み込まれていません</translation>
    </message>
    <message>
        <source>An export is already running</source>
        <translation>エクスポートはすでに実行中です</translation>
    </message>
    <message>
        <source>The isovalue must be finite</source>
        <translation>等値は有限でなければなりません</translation>
    </message>
    <message>
        <source>The sparse grid on screen does not cover the isovalue %1</source>
        <translation>表示中の疎グリッドは等値 %1 をカバーしていません</translation>
    </message>
    <message>
        <source>The ray-casting shaders cannot be built by this OpenGL driver: %1</source>
        <translation>この OpenGL ドライバではレイキャスティング用シェーダーを構築できません: %1</translation>
    </message>
    <message>
        <source>OpenGL could not be set up: %1</source>
        <translation>OpenGL を初期化できませんでした: %1</translation>
    </message>
    <message>
        <source>OpenGL is not available: the window system (Qt platform &quot;%1&quot;) could not create an OpenGL context. PolyIso needs OpenGL 4.5 core: check the graphics driver, or use Mesa&apos;s software renderer (llvmpipe).</source>
        <translation>OpenGL を使用できません: ウィンドウシステム (Qt プラットフォーム「%1」) が OpenGL コンテキストを作成できませんでした。PolyIso には OpenGL 4.5 コアが必要です。グラフィックスドライバーを確認するか、Mesa のソフトウェアレンダラー (llvmpipe) を使用してください。</translation>
    </message>
    <message>
        <source>OpenGL 4.5 core is not available: the driver gives OpenGL %1.%2 (%3). Update the graphics driver, or use Mesa&apos;s software renderer (llvmpipe).</source>
        <translation>OpenGL 4.5 コアを使用できません: ドライバーが提供するのは OpenGL %1.%2 (%3) です。グラフィックスドライバーを更新するか、Mesa のソフトウェアレンダラー (llvmpipe) を使用してください。</translation>
    </message>
    <message>
        <source>core profile</source>
        <translation>コアプロファイル</translation>
    </message>
    <message>
        <source>compatibility profile</source>
        <translation>互換プロファイル</translation>
    </message>
    <message>
        <source>no profile</source>
        <translation>プロファイルなし</translation>
    </message>
    <message>
        <source>polynomials built</source>
        <translation>構築した多項式</translation>
    </message>
    <message>
        <source>root iterations</source>
        <translation>根の反復</translation>
    </message>
    <message>
        <source>pyramid tests</source>
        <translation>ピラミッド判定</translation>
    </message>
    <message>
        <source>cells visited</source>
        <translation>訪れたセル</translation>
    </message>
    <message>
        <source>%1: no counters in paper march mode (the debug view counts the work of the Exact ray caster; the frame is drawn as usual)</source>
        <translation>%1: 論文のマーチングモードにはカウンタがありません (デバッグ表示は厳密レイキャスタの処理量を数えます。画像は通常どおり描画されます)</translation>
    </message>
    <message>
        <source>%1: mean %2, max %3 per pixel</source>
        <translation>%1: ピクセルあたり平均 %2、最大 %3</translation>
    </message>
    <message>
        <source>The chord tolerance must be 0 or a positive number of grid cells</source>
        <translation>弦の許容誤差は 0 または正の格子セル数でなければなりません</translation>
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
        <translation>構築をキャンセルしました</translation>
    </message>
    <message>
        <source>Not enough memory to build the grid</source>
        <translation>グリッドを構築するためのメモリが不足しています</translation>
    </message>
    <message>
        <source>A dense grid of %1x%2x%3 cells needs %4 MiB of GPU memory, more than the budget of %5 MiB; use sparse bricks or fewer cells</source>
        <translation>%1x%2x%3 セルの密なグリッドには %4 MiB の GPU メモリが必要で、予算の %5 MiB を超えています。疎ブリックを使うか、セル数を減らしてください</translation>
    </message>
    <message>
        <source>Not enough memory to export the mesh</source>
        <translation>メッシュをエクスポートするためのメモリが足りません</translation>
    </message>
</context>
<context>
    <name>RawDialog</name>
    <message>
        <source>Open raw volume</source>
        <translation>RAW ボリュームを開く</translation>
    </message>
    <message>
        <source>File: %1 (%2 bytes)</source>
        <translation>ファイル: %1 (%2 バイト)</translation>
    </message>
    <message>
        <source>Voxels along %1 (x fastest in the file)</source>
        <translation>%1 方向のボクセル数 (ファイル内では x が最も速く変化)</translation>
    </message>
    <message>
        <source>Voxel spacing along %1 in world units</source>
        <translation>%1 方向のボクセル間隔 (ワールド単位)</translation>
    </message>
    <message>
        <source>Dimensions:</source>
        <translation>サイズ:</translation>
    </message>
    <message>
        <source>Value type:</source>
        <translation>値の型:</translation>
    </message>
    <message>
        <source>Byte order:</source>
        <translation>バイト順:</translation>
    </message>
    <message>
        <source>Spacing:</source>
        <translation>間隔:</translation>
    </message>
    <message>
        <source>Bytes to skip before the voxel data (a header)</source>
        <translation>ボクセルデータの前にスキップするバイト数 (ヘッダー)</translation>
    </message>
    <message>
        <source>Header bytes:</source>
        <translation>ヘッダーのバイト数:</translation>
    </message>
    <message>
        <source>Layout needs %1 of the file&apos;s %2 bytes.</source>
        <translation>このレイアウトはファイルの %2 バイトのうち %1 バイトを使用します。</translation>
    </message>
    <message>
        <source>Layout needs %1 bytes but the file has only %2.</source>
        <translation>このレイアウトには %1 バイト必要ですが、ファイルは %2 バイトしかありません。</translation>
    </message>
    <message>
        <source>Little-endian</source>
        <translation>リトルエンディアン</translation>
    </message>
    <message>
        <source>Big-endian</source>
        <translation>ビッグエンディアン</translation>
    </message>
</context>
<context>
    <name>RenderPanel</name>
    <message>
        <source>Rendering</source>
        <translation>レンダリング</translation>
    </message>
    <message>
        <source>Exact (cell roots)</source>
        <translation>厳密 (セルごとの根)</translation>
    </message>
    <message>
        <source>Paper march (baseline)</source>
        <translation>論文のマーチング (ベースライン)</translation>
    </message>
    <message>
        <source>Exact: every crossing of the spline. Paper march: the paper&apos;s fixed steps, for comparison</source>
        <translation>厳密: スプラインとのすべての交差を求めます。論文のマーチング: 比較用に論文の固定ステップを使います</translation>
    </message>
    <message>
        <source>Mode:</source>
        <translation>モード:</translation>
    </message>
    <message>
        <source>Paper march: steps per ray (Mmax)</source>
        <translation>論文のマーチング: レイあたりのステップ数 (Mmax)</translation>
    </message>
    <message>
        <source>Mmax:</source>
        <translation>Mmax:</translation>
    </message>
    <message>
        <source>native</source>
        <translation>ネイティブ</translation>
    </message>
    <message>
        <source>Cells along the longest axis (0 = the volume&apos;s own resolution)</source>
        <translation>最長軸方向のセル数 (0 = ボリューム本来の解像度)</translation>
    </message>
    <message>
        <source>Build</source>
        <translation>構築</translation>
    </message>
    <message>
        <source>Rebuild the grid at this resolution in the background</source>
        <translation>この解像度でグリッドをバックグラウンドで再構築</translation>
    </message>
    <message>
        <source>Grid N:</source>
        <translation>グリッド N:</translation>
    </message>
    <message>
        <source>GPU memory the grid will take (dense coefficients and bounds)</source>
        <translation>グリッドが使用する GPU メモリ (密な係数と上下限)</translation>
    </message>
    <message>
        <source>Iso range:</source>
        <translation>等値の範囲:</translation>
    </message>
    <message>
        <source>Sparse bricks: keep the bricks for every isovalue in this range, so the isovalue moves inside it without re-bricking</source>
        <translation>疎ブリック: この範囲のすべての等値に必要なブリックを保持し、範囲内では再ブリック化せずに等値を動かせます</translation>
    </message>
    <message>
        <source>Lowest isovalue the sparse grid keeps bricks for</source>
        <translation>疎グリッドがブリックを保持する最小の等値</translation>
    </message>
    <message>
        <source>Highest isovalue the sparse grid keeps bricks for</source>
        <translation>疎グリッドがブリックを保持する最大の等値</translation>
    </message>
    <message>
        <source> MiB</source>
        <translation> MiB</translation>
    </message>
    <message>
        <source>no limit</source>
        <translation>制限なし</translation>
    </message>
    <message>
        <source>GPU memory a grid may take; a build or re-brick over it fails and the current scene stays</source>
        <translation>グリッドが使える GPU メモリ。これを超える構築や再ブリック化は失敗し、現在のシーンはそのまま残ります</translation>
    </message>
    <message>
        <source>GPU budget:</source>
        <translation>GPU 予算:</translation>
    </message>
    <message>
        <source>Light direction: azimuth in view space (degrees)</source>
        <translation>光源方向: ビュー空間での方位角 (度)</translation>
    </message>
    <message>
        <source>Light direction: elevation in view space (degrees)</source>
        <translation>光源方向: ビュー空間での仰角 (度)</translation>
    </message>
    <message>
        <source>Light:</source>
        <translation>光源:</translation>
    </message>
    <message>
        <source>Background colour</source>
        <translation>背景色</translation>
    </message>
    <message>
        <source>Background:</source>
        <translation>背景:</translation>
    </message>
    <message>
        <source>native resolution</source>
        <translation>ネイティブ解像度</translation>
    </message>
    <message>
        <source>native: %1 on the GPU</source>
        <translation>ネイティブ: GPU 上で %1</translation>
    </message>
    <message>
        <source>%1 on the GPU (paper&apos;s layout: %2)</source>
        <translation>GPU 上で %1 (論文のレイアウト: %2)</translation>
    </message>
    <message>
        <source>Off (shaded frame)</source>
        <translation>オフ (陰影付きの画像)</translation>
    </message>
    <message>
        <source>Cells visited</source>
        <translation>訪れたセル</translation>
    </message>
    <message>
        <source>Polynomials built</source>
        <translation>構築した多項式</translation>
    </message>
    <message>
        <source>Root iterations</source>
        <translation>根の反復</translation>
    </message>
    <message>
        <source>Pyramid tests</source>
        <translation>ピラミッド判定</translation>
    </message>
    <message>
        <source>Shows a heat map of the Exact ray caster&apos;s work per pixel instead of the shaded frame (black = none, yellow = the frame&apos;s largest count)</source>
        <translation>陰影付きの画像の代わりに、厳密レイキャスタのピクセルごとの処理量をヒートマップで表示します (黒 = なし、黄 = 画像内の最大値)</translation>
    </message>
    <message>
        <source>Debug view:</source>
        <translation>デバッグ表示:</translation>
    </message>
    <message>
        <source>Work of the last debug-view frame</source>
        <translation>最後のデバッグ表示画像の処理量</translation>
    </message>
</context>
<context>
    <name>Scene</name>
    <message>
        <source>bad value for property &apos;%1&apos;</source>
        <translation>プロパティ「%1」の値が不正です</translation>
    </message>
</context>
<context>
    <name>SlicePanel</name>
    <message>
        <source>Slice</source>
        <translation>スライス</translation>
    </message>
    <message>
        <source>Show slice</source>
        <translation>スライスを表示</translation>
    </message>
    <message>
        <source>An axis-aligned slice colour-mapped from the field (S)</source>
        <translation>フィールドの値をカラーマップで着色した軸平行スライス (S)</translation>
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
        <translation>軸:</translation>
    </message>
    <message>
        <source>Slice position across the domain</source>
        <translation>領域内でのスライスの位置</translation>
    </message>
    <message>
        <source>Position:</source>
        <translation>位置:</translation>
    </message>
    <message>
        <source>Slice opacity</source>
        <translation>スライスの不透明度</translation>
    </message>
    <message>
        <source>Opacity:</source>
        <translation>不透明度:</translation>
    </message>
    <message>
        <source>Grayscale</source>
        <translation>グレースケール</translation>
    </message>
    <message>
        <source>Viridis</source>
        <translation>Viridis</translation>
    </message>
    <message>
        <source>Cool to warm</source>
        <translation>寒色から暖色</translation>
    </message>
    <message>
        <source>Colour map:</source>
        <translation>カラーマップ:</translation>
    </message>
    <message>
        <source>Field value at the low end of the colour map</source>
        <translation>カラーマップの下端に対応するフィールド値</translation>
    </message>
    <message>
        <source>Field value at the high end of the colour map</source>
        <translation>カラーマップの上端に対応するフィールド値</translation>
    </message>
    <message>
        <source>Window:</source>
        <translation>ウィンドウ:</translation>
    </message>
    <message>
        <source>Clip box</source>
        <translation>クリップボックス</translation>
    </message>
    <message>
        <source>Clip to box</source>
        <translation>ボックスでクリップ</translation>
    </message>
    <message>
        <source>Clip box minimum along %1 (fraction of the domain)</source>
        <translation>%1 方向のクリップボックス最小値 (領域に対する割合)</translation>
    </message>
    <message>
        <source>Clip box maximum along %1 (fraction of the domain)</source>
        <translation>%1 方向のクリップボックス最大値 (領域に対する割合)</translation>
    </message>
    <message>
        <source>Min:</source>
        <translation>最小:</translation>
    </message>
    <message>
        <source>Max:</source>
        <translation>最大:</translation>
    </message>
</context>
<context>
    <name>StatusPanel</name>
    <message>
        <source>Cancel</source>
        <translation>キャンセル</translation>
    </message>
    <message>
        <source>Cancel the grid build (Esc); the current scene stays</source>
        <translation>グリッドの構築をキャンセル (Esc)。現在のシーンはそのまま残ります</translation>
    </message>
    <message>
        <source>Sparse grid: bricks stored on the GPU / all bricks of the grid</source>
        <translation>疎グリッド: GPU に格納されたブリック数 / グリッドの全ブリック数</translation>
    </message>
    <message>
        <source>Point set: the method that fitted it and the share of points it matches within its tolerance</source>
        <translation>点群: フィットに使われた手法と、許容誤差内に収まる点の割合</translation>
    </message>
    <message>
        <source>grid %1x%2x%3</source>
        <translation>グリッド %1x%2x%3</translation>
    </message>
    <message>
        <source>GPU %1</source>
        <translation>GPU %1</translation>
    </message>
    <message>
        <source>bricks %1/%2, re-bricking...</source>
        <translation>ブリック %1/%2、再ブリック化中...</translation>
    </message>
    <message>
        <source>bricks %1/%2</source>
        <translation>ブリック %1/%2</translation>
    </message>
    <message>
        <source>label map: smoothed</source>
        <translation>ラベルマップ: 平滑化済み</translation>
    </message>
    <message>
        <source>labels: smoothed</source>
        <translation>ラベル: 平滑化済み</translation>
    </message>
    <message>
        <source>smoothed (%1 voxels)</source>
        <translation>平滑化 (%1 ボクセル)</translation>
    </message>
    <message>
        <source>B-spline approximation</source>
        <translation>B スプライン近似</translation>
    </message>
    <message>
        <source>%1 ms</source>
        <translation>%1 ms</translation>
    </message>
    <message>
        <source>fit: %1 (auto), %2% of points within tolerance</source>
        <translation>フィット: %1（自動）、許容誤差内の点 %2%</translation>
    </message>
    <message>
        <source>fit: %1, %2% of points within tolerance</source>
        <translation>フィット: %1、許容誤差内の点 %2%</translation>
    </message>
    <message>
        <source>fit: %1 (auto)</source>
        <translation>フィット: %1（自動）</translation>
    </message>
    <message>
        <source>fit: %1</source>
        <translation>フィット: %1</translation>
    </message>
    <message>
        <source>value %1 at (%2, %3, %4)</source>
        <translation>(%2, %3, %4) での値 %1</translation>
    </message>
    <message>
        <source>robust MLS</source>
        <translation>ロバスト MLS</translation>
    </message>
    <message>
        <source>partition of unity</source>
        <translation>1 の分割</translation>
    </message>
    <message>
        <source>Wendland RBF</source>
        <translation>Wendland RBF</translation>
    </message>
    <message>
        <source>thin-plate RBF</source>
        <translation>薄板スプライン RBF</translation>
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
        <translation>等値面</translation>
    </message>
    <message>
        <source>Value:</source>
        <translation>値:</translation>
    </message>
    <message>
        <source>Colour of the main isosurface</source>
        <translation>メイン等値面の色</translation>
    </message>
    <message>
        <source>Surface colour</source>
        <translation>面の色</translation>
    </message>
    <message>
        <source>Colour:</source>
        <translation>色:</translation>
    </message>
    <message>
        <source>Opacity of the main isosurface (1 = opaque)</source>
        <translation>メイン等値面の不透明度 (1 = 不透明)</translation>
    </message>
    <message>
        <source>Opacity:</source>
        <translation>不透明度:</translation>
    </message>
    <message>
        <source>More isosurfaces</source>
        <translation>追加の等値面</translation>
    </message>
    <message>
        <source>Value</source>
        <translation>値</translation>
    </message>
    <message>
        <source>Colour</source>
        <translation>色</translation>
    </message>
    <message>
        <source>Opacity</source>
        <translation>不透明度</translation>
    </message>
    <message>
        <source>Transparent isosurfaces, composited front to back with the main one</source>
        <translation>メイン等値面とともに手前から奥へ合成される半透明の等値面</translation>
    </message>
    <message>
        <source>Add</source>
        <translation>追加</translation>
    </message>
    <message>
        <source>Add a transparent isosurface at the current isovalue</source>
        <translation>現在の等値に半透明の等値面を追加</translation>
    </message>
    <message>
        <source>Remove</source>
        <translation>削除</translation>
    </message>
    <message>
        <source>Remove the selected isosurface</source>
        <translation>選択した等値面を削除</translation>
    </message>
    <message>
        <source>At most %1 extra isosurfaces.</source>
        <translation>追加できる等値面は最大 %1 個です。</translation>
    </message>
    <message>
        <source>Isovalue of this surface</source>
        <translation>この面の等値</translation>
    </message>
    <message>
        <source>Colour of this surface</source>
        <translation>この面の色</translation>
    </message>
    <message>
        <source>Opacity of this surface</source>
        <translation>この面の不透明度</translation>
    </message>
</context>
<context>
    <name>main</name>
    <message>
        <source>Explore isosurfaces of smooth fields and volumes.</source>
        <translation>滑らかなフィールドとボリュームの等値面を探索します。</translation>
    </message>
    <message>
        <source>file, analytic:NAME or expr:... (default: the built-in scene)</source>
        <translation>ファイル、analytic:NAME または expr:... (既定: 組み込みシーン)</translation>
    </message>
    <message>
        <source>open a scene file</source>
        <translation>シーンファイルを開く</translation>
    </message>
    <message>
        <source>cells along the longest axis</source>
        <translation>最長軸方向のセル数</translation>
    </message>
    <message>
        <source>save a screenshot once the scene is built, then quit</source>
        <translation>シーンの構築後にスクリーンショットを保存して終了</translation>
    </message>
    <message>
        <source>screenshot size (default 1280x800)</source>
        <translation>スクリーンショットのサイズ (既定: 1280x800)</translation>
    </message>
    <message>
        <source>save a picture of the whole window once the scene is built, then quit</source>
        <translation>シーンの構築後にウィンドウ全体の画像を保存して終了する</translation>
    </message>
    <message>
        <source>cannot write &apos;%1&apos;</source>
        <translation>&apos;%1&apos; に書き込めません</translation>
    </message>
    <message>
        <source>keep only the grid bricks the scene needs on the GPU (Exact mode)</source>
        <translation>シーンに必要なグリッドのブリックだけを GPU に保持します (厳密モード)</translation>
    </message>
    <message>
        <source>use the dense grid (the default unless sparse bricks were chosen last time)</source>
        <translation>密なグリッドを使います (前回疎ブリックを選んでいなければ既定)</translation>
    </message>
    <message>
        <source>isovalue range the sparse grid keeps bricks for</source>
        <translation>疎グリッドがブリックを保持する等値の範囲</translation>
    </message>
    <message>
        <source>--sparse and --dense exclude each other</source>
        <translation>--sparse と --dense は同時に指定できません</translation>
    </message>
    <message>
        <source>bad --iso-range &apos;%1&apos; (expected LO:HI with LO &lt;= HI)</source>
        <translation>--iso-range &apos;%1&apos; が不正です (LO &lt;= HI の LO:HI が必要です)</translation>
    </message>
    <message>
        <source>PolyIso</source>
        <translation>PolyIso</translation>
    </message>
</context>
</TS>
