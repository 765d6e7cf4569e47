// View 4: convergence chart, best R over time.

#include <algorithm>
#include <array>
#include <string>

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include "detail/vtk_offscreen_window.hpp"
#include "detail/vtk_scene_tools.hpp"
#include "views.hpp"

namespace bullseye::render {

using namespace detail;

namespace {

// Distinct line colours (Okabe-Ito), 0..255.
constexpr std::array<std::array<unsigned char, 3>, 6> kSeriesColours = {{
    {0, 114, 178},
    {213, 94, 0},
    {0, 158, 115},
    {204, 121, 167},
    {230, 159, 0},
    {86, 180, 233},
}};

void styleText(vtkTextProperty* p, int size, bool bold = false) {
  p->SetFontFamilyToArial();
  p->SetFontSize(size);
  p->SetColor(0.1, 0.1, 0.1);
  p->SetBold(bold);
}

}  // namespace

RgbImage renderConvergence(const OffscreenContext& context, const TargetScene& target,
                           const ChartViewOptions& options) {
  const int height = context.height();
  auto window = makeRenderWindow(context);
  vtkNew<vtkContextView> view;
  view->SetRenderWindow(window);
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);

  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  std::string title = options.title + "\n" + target.name;
  if (options.show_result && !target.hasPlan())
    title += "  -  no plan found";
  else if (options.show_result)
    title += "  -  final R = " + formatMm(target.robustness_radius_mm) + " mm";
  chart->SetTitle(title);
  styleText(chart->GetTitleProperties(), fontPx(height, 0.03), true);

  double max_t = 0.0;
  double max_r = 0.0;
  std::size_t drawn = 0;
  for (const HistorySeries& series : target.history) {
    if (series.points.empty())
      continue;
    // A step line: best R holds until the next improvement.
    vtkNew<vtkTable> table;
    vtkNew<vtkDoubleArray> t;
    t->SetName("seconds");
    vtkNew<vtkDoubleArray> r;
    r->SetName(series.label.empty() ? "best R" : series.label.c_str());
    for (std::size_t i = 0; i < series.points.size(); ++i) {
      const auto& [seconds, radius] = series.points[i];
      if (i > 0) {
        t->InsertNextValue(seconds);
        r->InsertNextValue(series.points[i - 1].second);
      }
      t->InsertNextValue(seconds);
      r->InsertNextValue(radius);
      max_t = std::max(max_t, seconds);
      max_r = std::max(max_r, radius);
    }
    table->AddColumn(t);
    table->AddColumn(r);
    vtkPlot* line = chart->AddPlot(vtkChart::LINE);
    line->SetInputData(table, 0, 1);
    const auto& c = kSeriesColours[drawn % kSeriesColours.size()];
    line->SetColor(c[0], c[1], c[2], 255);
    line->SetWidth(std::max(1.0F, static_cast<float>(height) / 400.0F));
    ++drawn;
  }
  if (drawn == 0)
    chart->SetTitle(title + "\n(no history recorded)");
  chart->SetShowLegend(drawn > 1);
  if (drawn > 1)
    styleText(chart->GetLegend()->GetLabelProperties(), fontPx(height, 0.02));

  vtkAxis* x = chart->GetAxis(vtkAxis::BOTTOM);
  vtkAxis* y = chart->GetAxis(vtkAxis::LEFT);
  x->SetTitle(options.x_title);
  y->SetTitle("best R (mm)");
  for (vtkAxis* axis : {x, y}) {
    styleText(axis->GetTitleProperties(), fontPx(height, 0.024), true);
    styleText(axis->GetLabelProperties(), fontPx(height, 0.02));
    axis->SetBehavior(vtkAxis::FIXED);
  }
  x->SetRange(0.0, max_t > 0.0 ? max_t * 1.05 : 1.0);
  y->SetRange(0.0, max_r > 0.0 ? max_r * 1.1 : 1.0);

  return renderToImage(*window);
}

}  // namespace bullseye::render
