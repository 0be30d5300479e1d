"""What the render scripts share: a white render view at one time of a run,
with a source shown coloured by a point field and its colour bar."""
import paraview.simple as pv


def coloured_view(source, field, time):
    """A 1280 x 800 view at `time` showing `source` coloured by `field`."""
    view = pv.CreateRenderView()
    view.ViewSize = [1280, 800]
    view.ViewTime = time
    try:
        view.UseColorPaletteForBackground = 0  # ParaView >= 5.10
    except AttributeError:
        pass
    view.Background = [1, 1, 1]
    display = pv.Show(source, view)
    pv.ColorBy(display, ("POINTS", field))  # deal.II writes every field as point data
    display.RescaleTransferFunctionToDataRange(True, False)
    display.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(pv.GetColorTransferFunction(field), view)
    bar.Title = field.replace("_", " ")
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    return view
